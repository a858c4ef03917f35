import doctest
import importlib

import cv2
import pytest

from rtx_sim import contact_sheet

MODULES = ['rtx_sim.commands', 'rtx_sim.eye', 'rtx_sim.imitation', 'rtx_sim.poses',
           'rtx_sim.world']


@pytest.mark.parametrize('name', MODULES)
def test_docstring_examples_run(name, needs_gl):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0


def test_contact_sheet_cli(tmp_path, needs_gl, capsys):
    out = tmp_path / 'sheet.png'
    assert contact_sheet.main(['--out', str(out)]) == 0
    img = cv2.imread(str(out), cv2.IMREAD_GRAYSCALE)
    assert img is not None and img.shape[0] > 192 * 4 and img.shape[1] > 256 * 4
    assert 'wrote' in capsys.readouterr().out
    assert [p.name for p in tmp_path.iterdir()] == ['sheet.png']  # no temporary left


def test_contact_sheet_bad_out(tmp_path):
    with pytest.raises(SystemExit):
        contact_sheet.main(['--out', str(tmp_path / 'sheet.jpg')])
