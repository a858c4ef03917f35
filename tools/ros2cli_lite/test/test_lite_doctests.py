"""Run the Examples sections of the library docstrings."""

import doctest
import importlib

import pytest

MODULES = ['ament', 'argtypes', 'bagfile', 'completion', 'helplayout', 'interfaces', 'msgconv',
           'paramvalues', 'session', 'stats', 'cli', 'daemon', 'verbs.action', 'verbs.bag',
           'verbs.doctor', 'verbs.node', 'verbs.service', 'verbs.topic']


@pytest.mark.parametrize('name', MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(f'ros2cli_lite.{name}')
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert result.failed == 0
