import doctest
import importlib
import os

import cv2
import numpy as np
import pytest

from rtx_sim import contact_sheet

MODULES = ['rtx_sim.commands', 'rtx_sim.eye', 'rtx_sim.imitation', 'rtx_sim.poses',
           'rtx_sim.render', 'rtx_sim.scene', 'rtx_sim.world']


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


def test_contact_sheet_shows_every_camera_of_every_scene(needs_gl):
    from rtx_sim.world import World
    shown: dict[str, set] = {}
    for scene, _label, _opts, cams in contact_sheet._variants():
        shown.setdefault(scene, set()).update(cams)
    for scene, cams in shown.items():
        with World(scene) as world:
            assert cams == set(world.camera_names), scene


def test_contact_sheet_png_gets_the_mode_of_any_new_file(tmp_path):
    old = os.umask(0o022)
    try:
        (tmp_path / 'plain').write_bytes(b'')
        contact_sheet.write_png_atomic(tmp_path / 'sheet.png', np.zeros((4, 4), np.uint8))
    finally:
        os.umask(old)
    assert (tmp_path / 'sheet.png').stat().st_mode & 0o777 == \
        (tmp_path / 'plain').stat().st_mode & 0o777 == 0o644
    assert cv2.imread(str(tmp_path / 'sheet.png'), cv2.IMREAD_GRAYSCALE).shape == (4, 4)
    assert sorted(p.name for p in tmp_path.iterdir()) == ['plain', 'sheet.png']


def test_contact_sheet_bad_out(tmp_path):
    with pytest.raises(SystemExit):
        contact_sheet.main(['--out', str(tmp_path / 'sheet.jpg')])
