import numpy as np
import pytest

from rtx_sim import APPEARANCES, Eye, SceneOptions, World, commands

pytestmark = pytest.mark.usefixtures('needs_gl')


def _pose(world, arm, cmd):
    q = world.joint_positions(arm)
    names = [n.split('_', 1)[1] for n in world.joint_names(arm)]
    part = commands.to_joint(world.arm_kind(arm), cmd)
    for col, joint in enumerate(('shoulder', 'elbow', 'zed')[: len(cmd)]):
        q[names.index(joint)] = part[col]
    world.set_joint_positions(arm, q)


def _camera_arm(camera):
    return camera.split('_')[0]


def _looks_horizontally(world, camera):
    # a camera looks along its -z axis; horizontal when that axis has no vertical part
    axis = -world.data.cam_xmat[world.model.camera(camera).id].reshape(3, 3)[:, 2]
    return abs(axis[2]) < 0.1


@pytest.mark.parametrize('scene, cmds', [
    ('scene_2d', [(0.2, 0.5), (0.6, 0.9), (0.45, 0.3)]),
    ('scene_3d', [(0.3, 0.6, 0.2), (0.8, 0.95, 0.9)]),
])
def test_projected_hand_lies_on_the_dark_arm(scene, cmds):
    far_checks = 0
    with World(scene) as w:
        for cmd in cmds:
            for cam in w.camera_names:
                arm = _camera_arm(cam)
                _pose(w, arm, cmd)
                img = w.render(cam)
                assert img.shape == (192, 256) and img.dtype == np.uint8
                background = np.median(img)
                for point in (w.hand_position(arm), w.elbow_position(arm)):
                    u, v = w.project(cam, point)
                    assert 0 <= u < 256 and 0 <= v < 192
                    patch = img[int(v) - 1:int(v) + 2, int(u) - 1:int(u) + 2]
                    if w.arm_kind(arm) == 'rtx' and _looks_horizontally(w, cam):
                        # the hand and elbow sites lie on top faces, which a camera at the
                        # arm's height sees edge-on: the point is on the silhouette's edge
                        assert patch.min() < 90, (cam, cmd, patch)
                    elif w.arm_kind(arm) == 'rtx':
                        assert patch.max() < 90, (cam, cmd, patch)
                    else:  # bare skin: darker than the table, not black
                        assert patch.max() < background - 40, (cam, cmd, patch)
                # a point well away from the arm (the shoulder's opposite side) is background
                far = w.hand_position(arm).copy()
                base = w.data.xpos[w.model.body(f'{arm}/upper_arm').id]
                far[:2] = base[:2] - 1.6 * (far[:2] - base[:2])
                if scene == 'scene_2d':
                    uf, vf = w.project(cam, far)
                    if 0 <= uf < 256 and 0 <= vf < 192:
                        assert img[int(vf), int(uf)] > background - 30
                        far_checks += 1
    assert far_checks >= 2 or scene == 'scene_3d'


def test_each_appearance_gives_a_different_image():
    images = {}
    for look in APPEARANCES:
        with World('scene_2d', SceneOptions(appearance=look)) as w:
            _pose(w, 'human', (0.35, 0.7))
            images[look] = w.render('human_overhead').astype(int)
            apprentice = w.render('apprentice_overhead')
        images.setdefault('_apprentice', apprentice)
        np.testing.assert_array_equal(apprentice, images['_apprentice'])  # only the person
    looks = list(APPEARANCES)
    for i, a in enumerate(looks):
        for b in looks[i + 1:]:
            changed = np.sum(np.abs(images[a] - images[b]) > 20)
            assert changed > 150, (a, b, changed)
    # the black sleeve is the darkest arm, and darker than bare skin on the eye
    eyes = {k: Eye()(images[k].astype(np.uint8)) for k in looks}
    assert eyes['black'].sum() > eyes['grey'].sum() > eyes['skin'].sum()


def test_dark_arm_reads_near_one_background_near_zero():
    with World('scene_2d') as w:
        e = Eye()(w.render('apprentice_overhead'))
        assert e.max() > 0.75          # a block fully covered by the dark RTX
        assert np.median(e) < 0.25     # most blocks are background
        assert e[0, 0] < 0.25 and e[0, -1] < 0.25


@pytest.mark.parametrize('camera', ['human_overhead', 'apprentice_overhead'])
def test_background_reads_its_grey_level_and_soft_light_clears_it(camera):
    """The eye maps white to 0, not the background: the light table reads 1 - grey / 255
    (above 0); a soft-light offset at that level clears it to 0 and keeps the arm."""
    with World('scene_2d') as w:
        image = w.render(camera)
    grey = float(np.median(image))                 # the table fills most of the view
    assert 150 < grey < 255
    level = 1.0 - grey / 255.0
    e = Eye()(image)
    background = np.isclose(e, level, atol=0.5 / 255)
    assert background.mean() > 0.5 and e.min() == pytest.approx(level, abs=0.5 / 255)
    cleared = Eye(soft_light_offset=level + 1.0 / 255)(image)
    assert np.all(cleared[background] == 0.0)
    assert cleared.max() > 0.0 and np.argmax(cleared) == np.argmax(e)


def test_options_change_the_image():
    with World('scene_2d') as w:
        base = w.render('apprentice_overhead').astype(int)
    means = {}
    for light in ('dim', 'bright'):
        with World('scene_2d', SceneOptions(lighting=light)) as w:
            means[light] = w.render('apprentice_overhead').mean()
    assert means['dim'] < base.mean() < means['bright']
    for kw in ({'distractors': 'outside'}, {'distractors': 'inside'},
               {'noisy_background': True}):
        with World('scene_2d', SceneOptions(**kw)) as w:
            img = w.render('apprentice_overhead').astype(int)
        assert np.sum(np.abs(img - base) > 20) > 50, kw
    # objects outside the envelope leave the arm's part of the image alone
    with World('scene_2d', SceneOptions(distractors='outside')) as w:
        img = w.render('apprentice_overhead').astype(int)
        u, v = w.project('apprentice_overhead', w.hand_position('apprentice'))
    assert abs(img[int(v), int(u)] - base[int(v), int(u)]) < 3


def test_image_size_option_and_bad_camera():
    with World('scene_3d', SceneOptions(width=128, height=96)) as w:
        img = w.render('master_oblique')
        assert img.shape == (96, 128)
        with pytest.raises(ValueError, match=r"camera must be one of \("):
            w.render('ceiling')
        with pytest.raises(ValueError, match=r"camera must be one of"):
            w.project('ceiling', [0, 0, 0])
    w = World('scene_2d')
    w.close()
    with pytest.raises(RuntimeError, match='this World is closed'):
        w.render('apprentice_overhead')


def test_no_gl_gives_a_clear_runtime_error(monkeypatch):
    import mujoco

    def broken(*args, **kwargs):
        raise mujoco.FatalError('gladLoadGL error')

    w = World('scene_2d')
    monkeypatch.setattr(mujoco, 'Renderer', broken)
    with pytest.raises(RuntimeError, match=r'set MUJOCO_GL=egl .* or MUJOCO_GL=osmesa'):
        w.render('apprentice_overhead')
    w.close()


def test_the_camera_sized_offscreen_buffer_renders_what_a_larger_one_does():
    """The World sizes its offscreen buffer to its images (less to clear and multisample
    each frame); the pixels equal those of the same model on the scene file's larger
    buffer."""
    import copy

    import cv2
    import mujoco

    from rtx_sim.world import scene_path

    file_width = mujoco.MjSpec.from_file(str(scene_path('scene_2d'))).visual.global_.offwidth
    with World('scene_2d') as w:
        assert w.model.vis.global_.offwidth == 256 < file_width
        q = w.joint_positions('apprentice')
        q[[1, 2]] = commands.to_joint('rtx', [0.4, 0.7])
        w.set_joint_positions('apprentice', q)
        ours = w.render('human_overhead')
        larger = copy.copy(w.model)
        larger.vis.global_.offwidth, larger.vis.global_.offheight = 1024, 768
        with mujoco.Renderer(larger, height=192, width=256) as renderer:
            renderer.update_scene(w.data, camera='human_overhead')
            reference = cv2.cvtColor(renderer.render(), cv2.COLOR_RGB2GRAY)
    assert w.model.vis.global_.offwidth == 256      # the copy's change stayed in the copy
    np.testing.assert_array_equal(ours, reference)


def test_antialiasing_softens_edges_and_hardly_moves_the_eye():
    """Multisampling adds intermediate greys at the arm's edges; the block means of the
    eye barely change."""
    eye = Eye(12, 16)
    images = {}
    for antialias in (False, True):
        with World('scene_2d', SceneOptions(antialias=antialias)) as w:
            images[antialias] = w.render('human_overhead')
    hard, soft = images[False], images[True]
    assert not np.array_equal(hard, soft)
    assert len(np.unique(soft)) > len(np.unique(hard))   # edge pixels between the shades
    assert np.abs(eye(soft) - eye(hard)).max() < 0.05
    with pytest.raises(TypeError, match='antialias must be a bool'):
        SceneOptions(antialias=1)
