"""The ROS-free cores of the nodes: conversions, TINMAN's logic, the brain, graph parameters."""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from sensor_msgs.msg import Image, JointState

from eye_arm_nodes.cores.tinman import (
    RepeatBuffer,
    TinmanMemory,
    arm_settled,
    closed_loop_command,
    split_poses,
)
from eye_arm_nodes.nodes import conversions as conv

os.environ.setdefault('MUJOCO_GL', 'egl')


def make_image(pixels: np.ndarray, encoding: str, pad: int = 0) -> Image:
    msg = Image(height=pixels.shape[0], width=pixels.shape[1], encoding=encoding)
    row = pixels.reshape(pixels.shape[0], -1)
    if pad:
        row = np.hstack([row, np.zeros((row.shape[0], pad), np.uint8)])
    msg.step = row.shape[1]
    msg.data = row.tobytes()
    return msg


# ---------------------------------------------------------------------- conversions
def test_mono8_round_trip_and_padded_step():
    grey = np.arange(6 * 8, dtype=np.uint8).reshape(6, 8)
    assert np.array_equal(conv.image_to_grey(make_image(grey, 'mono8')), grey)
    assert np.array_equal(conv.image_to_grey(make_image(grey, 'mono8', pad=3)), grey)
    back = conv.grey_to_image(Image, grey, Image().header.stamp, 'cam')
    assert back.step == 8 and back.encoding == 'mono8'
    assert np.array_equal(conv.image_to_grey(back), grey)


def test_rgb_and_bgr_give_the_same_luma():
    rgb = np.zeros((2, 2, 3), np.uint8)
    rgb[0, 0] = (255, 0, 0)
    rgb[0, 1] = (0, 255, 0)
    rgb[1, 0] = (0, 0, 255)
    rgb[1, 1] = (10, 20, 30)
    expected = np.rint(rgb @ np.array([0.299, 0.587, 0.114])).astype(np.uint8)
    assert np.array_equal(conv.image_to_grey(make_image(rgb, 'rgb8')), expected)
    assert np.array_equal(conv.image_to_grey(make_image(rgb[..., ::-1].copy(), 'bgr8')),
                          expected)


@pytest.mark.parametrize('mutate,message', [
    (lambda m: setattr(m, 'encoding', '16UC1'), "encoding '16UC1' is not accepted"),
    (lambda m: setattr(m, 'height', 0), 'is not accepted; width and height'),
    (lambda m: setattr(m, 'step', 3), 'smaller than a row'),
    (lambda m: setattr(m, 'data', b''), 'image data has 0 bytes'),
])
def test_bad_images_are_refused_with_the_reason(mutate, message):
    msg = make_image(np.zeros((4, 4), np.uint8), 'mono8')
    mutate(msg)
    with pytest.raises(ValueError, match=message):
        conv.image_to_grey(msg)


def test_wrong_size_is_refused_naming_the_expected_one():
    msg = make_image(np.zeros((4, 6), np.uint8), 'mono8')
    with pytest.raises(ValueError, match='expects 256x192'):
        conv.image_to_grey(msg, (192, 256))


def test_eye_checks():
    from apprentice_msgs.msg import EyeImage
    eye = conv.array_to_eye(EyeImage, np.full((2, 3), 0.5), EyeImage().header.stamp, 'c')
    assert conv.eye_to_array(eye).shape == (2, 3)
    eye.data = [0.5] * 5 + [1.5]
    with pytest.raises(ValueError, match=r'eye values must lie in \[0, 1\]'):
        conv.eye_to_array(eye)
    eye.data = [0.5] * 5
    with pytest.raises(ValueError, match='needs 6'):
        conv.eye_to_array(eye)


def test_command_and_joint_state_checks():
    from apprentice_msgs.msg import ArmCommand
    cmd = conv.array_to_command(ArmCommand, [0.2, 0.4, 0.6])
    assert cmd.use_z and conv.command_to_array(cmd).tolist() == pytest.approx([0.2, 0.4, 0.6])
    assert conv.command_to_array(cmd, use_z=False).tolist() == pytest.approx([0.2, 0.4])
    cmd.elbow = float('nan')
    with pytest.raises(ValueError, match='NaN or inf'):
        conv.command_to_array(cmd)
    js = conv.joint_state(JointState, ['a', 'b'], [1.0, 2.0], [0.0, 0.0],
                          JointState().header.stamp)
    assert conv.joint_state_positions(js, ['b', 'a']).tolist() == [2.0, 1.0]
    with pytest.raises(ValueError, match="lacks \\['c'\\]"):
        conv.joint_state_positions(js, ['c'])


# ---------------------------------------------------------------------- TINMAN's logic
def test_split_poses_spreads_the_test_poses():
    poses = np.linspace(0, 1, 97)[:, None].repeat(2, axis=1)
    plan = split_poses(poses, 9)
    test_index = [i for i, (_, which) in enumerate(plan) if which == 'test']
    assert len(plan) == 97 and len(test_index) == 9
    gaps = np.diff(test_index)
    assert gaps.min() >= 10 and gaps.max() <= 12          # evenly spread: 97 / 9 ~ 10.8
    assert test_index[0] >= 3 and test_index[-1] <= 93    # not crowded at the ends
    with pytest.raises(ValueError, match='n_test must be in'):
        split_poses(poses, 97)


def test_closed_loop_moves_by_the_difference_and_stays_in_the_envelope():
    env = np.array([[0.1, 0.9], [0.2, 1.0]])
    c = closed_loop_command(np.array([0.5, 0.5]), np.array([0.7, 0.5]), np.array([0.5, 0.6]),
                            0.5, env)
    assert c.tolist() == pytest.approx([0.6, 0.45])
    c = closed_loop_command(np.array([0.85, 0.5]), np.array([1.0, 0.5]), np.array([0.0, 0.5]),
                            1.0, env)
    assert c.tolist() == pytest.approx([0.9, 0.5])


def test_arm_settled():
    assert arm_settled(np.array([0.0, 1.0]), np.array([0.005, 1.0]), np.array([0.01]), 0.01,
                       0.02)
    assert not arm_settled(np.array([0.0]), np.array([0.02]), np.array([0.0]), 0.01, 0.02)
    assert not arm_settled(np.array([0.0]), np.array([0.0]), np.array([0.5]), 0.01, 0.02)


def test_repeat_buffer_replays_in_time_and_survives_saving(tmp_path):
    buffer = RepeatBuffer()
    for k in range(5):
        buffer.append(10.0 + 0.5 * k, [0.1 * k, 0.2])
    assert buffer.command_at(0.0).tolist() == [0.0, 0.2]
    assert buffer.command_at(1.2).tolist() == pytest.approx([0.2, 0.2])
    assert buffer.command_at(2.5) is None
    buffer.save(tmp_path / 'r.npz')
    again = RepeatBuffer.load(tmp_path / 'r.npz')
    assert np.allclose(again.arrays()[1], buffer.arrays()[1])
    (tmp_path / 'bad.npz').write_bytes(b'PK\x03\x04 truncated')
    with pytest.raises(ValueError, match='not a readable npz'):
        RepeatBuffer.load(tmp_path / 'bad.npz')


def test_tinman_memory_refuses_newer_and_unknown(tmp_path):
    TinmanMemory(age=3, epoch=7).save(tmp_path / 't.json')
    assert TinmanMemory.load(tmp_path / 't.json').age == 3
    (tmp_path / 'n.json').write_text('{"age": 1, "format_version": 99}')
    with pytest.raises(ValueError, match='newer than this program'):
        TinmanMemory.load(tmp_path / 'n.json')
    (tmp_path / 'u.json').write_text('{"age": 1, "format_version": 1, "pickle": 1}')
    with pytest.raises(ValueError, match='unknown fields'):
        TinmanMemory.load(tmp_path / 'u.json')


# ---------------------------------------------------------------------- graph parameters
def test_overrides_win_over_the_scenario_file_and_reach_every_node(tmp_path):
    import yaml

    from eye_arm_nodes.supervision.graph_spec import GraphOptions, apprentice_graph
    specs = apprentice_graph(GraphOptions('2d', '/mem', '', {'tinman': {'n_poses': 20}}),
                             tmp_path)
    params = yaml.safe_load((tmp_path / 'params.yaml').read_text())
    assert params['/tinman/tinman']['ros__parameters']['n_poses'] == 20
    assert all(p['ros__parameters']['scenario'] == '2d' for p in params.values())
    tinman = yaml.safe_load(Path(specs[-1].params_file).read_text())   # what TINMAN gets
    assert tinman['/tinman/tinman']['ros__parameters']['memory_dir'] == '/mem'
    assert tinman['/tinman/tinman']['ros__parameters']['n_poses'] == 20
    names = [s.name for s in specs]
    assert names == ['rtx_driver', 'master_arm', 'human_overhead', 'apprentice_overhead',
                     'eye_arm_neuron', 'tinman']
    with pytest.raises(ValueError, match='unknown nodes'):
        apprentice_graph(GraphOptions('2d', overrides={'nobody': {}}), tmp_path)


def test_respawn_asks_every_node_but_the_recorder_to_respawn_from_a_warm_spare(tmp_path,
                                                                               capsys):
    from eye_arm_nodes.supervision.bringup import main as bringup_main
    from eye_arm_nodes.supervision.graph_spec import GraphOptions, apprentice_graph
    plain = apprentice_graph(GraphOptions('3d', record=str(tmp_path / 'run.mcap')), tmp_path)
    assert not any(s.respawn or s.warm_spare for s in plain)
    specs = apprentice_graph(GraphOptions('3d', record=str(tmp_path / 'run.mcap'),
                                          respawn=True), tmp_path)
    flags = {s.name: (s.respawn, s.warm_spare) for s in specs}
    assert flags.pop('recorder') == (False, False)   # it would start its file anew
    assert len(flags) == 8 and set(flags.values()) == {(True, True)}   # 4 cameras in 3D
    with pytest.raises(SystemExit):      # the bringup offers it
        bringup_main(['--help'])
    assert '--respawn' in capsys.readouterr().out


# ---------------------------------------------------------------------- the brain
def test_brain_learns_from_rendered_images_and_saves(tmp_path):
    """Pose the simulated person, render, learn; the classic neuron fits the training set."""
    from eye_arm_nodes.cores.brain import EyeArmBrain
    from rtx_sim import HumanImitator, World, poses
    world = World('scene_2d')
    person = HumanImitator(error_std_deg=0.0)
    brain = EyeArmBrain(('shoulder', 'elbow'))
    try:
        for cmd in poses.teaching_poses('2d', 30, seed=1):
            world.set_joint_positions('human', person.imitate(cmd))
            brain.add_example('train', brain.see(world.render('human_overhead')), cmd)
    except RuntimeError as exc:
        pytest.skip(f'no offscreen GL: {exc}')
    finally:
        world.close()
    X, Y = brain.memory.arrays('train')
    baseline = np.sqrt(np.mean((Y - Y.mean(axis=0)) ** 2, axis=0))
    result = brain.train('classic', {'epochs': 2000})
    assert np.all(result.rmse < 0.5 * baseline)          # learned far more than the mean
    brain.train('maxmin_alpha')
    assert brain.active == 'maxmin_alpha'
    brain.save(tmp_path)
    again = EyeArmBrain(('shoulder', 'elbow'))
    again.load(tmp_path)
    assert sorted(again.models) == ['classic', 'maxmin_alpha']
    eye = X[0].reshape(12, 16)
    assert np.allclose(again.predict(eye, 'classic'), brain.predict(eye, 'classic'))
    with pytest.raises(ValueError, match='holds joints'):
        EyeArmBrain(('shoulder', 'elbow', 'z')).load(tmp_path)
    with pytest.raises(ValueError, match='unknown model kind'):
        brain.train('perceptron')


def test_brain_cross_validates_on_training_examples_only():
    """CV errors are those of the out-of-fold predictions; test examples play no part."""
    from eye_arm_nodes.cores.brain import EyeArmBrain
    from fuzzy_core.eye_arm import make_model
    rng = np.random.default_rng(5)
    brain = EyeArmBrain(('shoulder', 'elbow'), rows=2, cols=3)
    X, Y = rng.uniform(0.0, 1.0, (6, 6)), rng.uniform(0.2, 0.8, (6, 2))
    for x, y in zip(X, Y, strict=True):
        brain.add_example('train', x.reshape(2, 3), y)
    brain.add_example('test', np.zeros((2, 3)), [0.5, 0.5])   # would change folds if used
    pred = np.zeros_like(Y)
    for held, rest in (([0, 3], [1, 2, 4, 5]), ([1, 4], [0, 2, 3, 5]), ([2, 5], [0, 1, 3, 4])):
        model = make_model('maxmin_alpha_0')
        model.fit(X[rest], Y[rest])
        pred[held] = np.clip(model.predict(X[held]), 0.0, 1.0)
    result = brain.train('maxmin_alpha_0', cv_folds=3)
    np.testing.assert_allclose(result.cv_rmse, np.sqrt(((pred - Y) ** 2).mean(axis=0)))
    plain = make_model('maxmin_alpha_0')
    plain.fit(X, Y)                       # the model kept is trained on all training examples
    np.testing.assert_allclose(brain.predict(X[0].reshape(2, 3)),
                               np.clip(plain.predict(X[:1]).ravel(), 0.0, 1.0))
    assert brain.train('maxmin_alpha_0').cv_rmse is None
    # the active model reads 2 x 3 eyes, not two stacked views of them
    assert brain.reads(np.zeros((2, 3))) and not brain.reads(np.zeros((4, 3)))
    assert EyeArmBrain(('shoulder', 'elbow'), rows=2, cols=3).reads(np.zeros((4, 3)))
    for folds in (1, 7):
        with pytest.raises(ValueError, match=r'cv_folds must be 0 or in \[2, 6\] for 6'):
            brain.train('maxmin_alpha_0', cv_folds=folds)


# ---------------------------------------------------------------------- camera backends
def test_opencv_backend_reads_a_video_file(tmp_path):
    import cv2

    from eye_arm_nodes.cores.camera_backends import CameraConfig, OpenCVCamera, make_camera
    path = tmp_path / 'arm.avi'
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*'MJPG'), 10, (320, 240))
    if not writer.isOpened():
        pytest.skip('this OpenCV build writes no MJPG video')
    for k in range(5):
        frame = np.full((240, 320, 3), 230, np.uint8)
        cv2.rectangle(frame, (40 * k, 100), (40 * k + 60, 140), (20, 20, 20), -1)
        writer.write(frame)
    writer.release()
    camera = make_camera('opencv', CameraConfig(name='webcam', device=str(path), loop=False))
    assert isinstance(camera, OpenCVCamera)
    frames = []
    while (frame := camera.read()) is not None:
        frames.append(frame)
    camera.close()
    assert len(frames) == 5
    assert frames[0].shape == (192, 256) and frames[0].dtype == np.uint8
    # the dark bar moves right: its mean column grows frame after frame
    centres = [np.nonzero(f.min(axis=0) < 128)[0].mean() for f in frames]
    assert all(b > a for a, b in zip(centres, centres[1:], strict=False))
    with pytest.raises(ValueError, match='does not exist'):
        make_camera('opencv', CameraConfig(name='x', device=str(tmp_path / 'none.avi')))
    with pytest.raises(ValueError, match='unknown camera backend'):
        make_camera('kinect', CameraConfig(name='x'))


def test_sim_camera_renders_again_only_when_the_scene_moved():
    """A frame of a scene that has not moved is the last one (rendering is deterministic);
    any joint that moved more than STILL since the last render, even in small steps, gives
    a new frame, the same as a fresh world renders in that posture."""
    from eye_arm_nodes.cores.camera_backends import CameraConfig, SimCamera
    from rtx_sim import SceneOptions, World
    config = CameraConfig(name='human_overhead', scene='scene_2d')
    camera = SimCamera(config)
    arms = camera.world.arms
    q = {arm: np.array(camera.world.joint_positions(arm)) for arm in arms}

    def fresh(posture):
        with World('scene_2d', SceneOptions(width=config.width, height=config.height)) as w:
            for arm, value in posture.items():
                w.set_joint_positions(arm, value)
            return w.render(config.name)

    for arm in arms:
        camera.set_arm(arm, q[arm])
    first = camera.read()
    assert camera.read() is first
    np.testing.assert_array_equal(first, fresh(q))
    master = [a for a in arms if a != 'apprentice'][0]
    step = np.zeros_like(q[master])
    step[1] = 0.6 * SimCamera.STILL
    camera.set_arm(master, q[master] + step)          # less than STILL: the same frame
    assert camera.read() is first
    camera.set_arm(master, q[master] + 2 * step)      # 1.2 STILL since the render: new
    assert camera.read() is not first and camera.renders == 2
    moved = {**q, master: q[master] + np.array([0.0, 0.3, 0.0][:len(step)])}
    camera.set_arm(master, moved[master])
    frame = camera.read()
    assert np.any(frame != first)
    np.testing.assert_array_equal(frame, fresh(moved))
    assert camera.renders == 3                        # of 6 frames read
    camera.close()


# ---------------------------------------------------------------------- repeat a recording
def test_repeat_buffer_from_a_recorded_follow(tmp_path):
    """Only the commands given while TINMAN followed are replayed, in their timing."""
    from apprentice_msgs.msg import ArmCommand, TinmanState
    from rclpy.serialization import serialize_message

    from eye_arm_nodes.recording.mcap_io import McapRecorderWriter
    from eye_arm_nodes.recording.replay import repeat_buffer_from_recording
    path = tmp_path / 'follow.mcap'
    writer = McapRecorderWriter()
    writer.open(str(path))
    writer.add_topic('/apprentice/command', 'apprentice_msgs/msg/ArmCommand')
    writer.add_topic('/tinman/state', 'apprentice_msgs/msg/TinmanState')

    def at(t):
        return int(t * 1e9)

    for t, behaviour in ((100.0, 'watch'), (101.0, 'follow'), (103.0, 'idle')):
        writer.write('/tinman/state', serialize_message(TinmanState(behaviour=behaviour)),
                     at(t), at(t))
    for k in range(30):  # 0.1 s apart from t = 100.5: 5 during watch, 20 in follow, 5 after
        t = 100.5 + 0.1 * k
        msg = conv.array_to_command(ArmCommand, [0.3 + 0.01 * k, 0.6])
        msg.header.stamp.sec, msg.header.stamp.nanosec = int(t), int(round((t % 1) * 1e9))
        writer.write('/apprentice/command', serialize_message(msg), at(t), at(t))
    writer.close()
    buffer = repeat_buffer_from_recording(path, 2)
    times, cmds = buffer.arrays()
    assert len(buffer) == 20
    assert cmds[0].tolist() == pytest.approx([0.35, 0.6])
    assert times[-1] == pytest.approx(1.9, abs=1e-6)
    with pytest.raises(ValueError, match='not an MCAP recording'):
        repeat_buffer_from_recording(tmp_path / 'follow.txt', 2)
    with pytest.raises(ValueError, match='during dance'):
        repeat_buffer_from_recording(path, 2, behaviour='dance')


def test_repeat_keeps_a_command_logged_before_the_state_that_announced_it(tmp_path):
    """The state is judged by its stamp: a follow state stamped before the first follow
    command but received by the recorder after it still claims that command."""
    from apprentice_msgs.msg import ArmCommand, TinmanState
    from rclpy.serialization import serialize_message

    from eye_arm_nodes.recording.mcap_io import McapRecorderWriter
    from eye_arm_nodes.recording.replay import repeat_buffer_from_recording
    path = tmp_path / 'follow.mcap'
    writer = McapRecorderWriter()
    writer.open(str(path))
    writer.add_topic('/apprentice/command', 'apprentice_msgs/msg/ArmCommand')
    writer.add_topic('/tinman/state', 'apprentice_msgs/msg/TinmanState')

    def stamped(msg, t):
        msg.header.stamp.sec, msg.header.stamp.nanosec = int(t), int(round((t % 1) * 1e9))
        return msg

    # logged (received) at 10.02, stamped (published) at 10.00
    writer.write('/tinman/state',
                 serialize_message(stamped(TinmanState(behaviour='follow'), 10.0)),
                 int(10.02e9), int(10.02e9))
    for k in range(5):  # the first command is stamped 10.01 and logged 10.015
        t = 10.01 + 0.1 * k
        msg = stamped(conv.array_to_command(ArmCommand, [0.1 * (k + 1), 0.5]), t)
        writer.write('/apprentice/command', serialize_message(msg), int((t + 0.005) * 1e9),
                     int((t + 0.005) * 1e9))
    writer.close()
    times, cmds = repeat_buffer_from_recording(path, 2).arrays()
    assert len(cmds) == 5
    assert cmds[0].tolist() == pytest.approx([0.1, 0.5])


# ---------------------------------------------------------------------- the report
def test_report_written_again_from_run_json_keeps_the_run_order_and_an_ordinary_mode(
        tmp_path):
    """``--report-only`` reads run.json back: the timings table keeps the run's order; the
    report's files get the mode of any new file (0666 less the umask), not 0600."""
    from eye_arm_nodes.cores.brain import EyeArmBrain
    from eye_arm_nodes.report.run_report import RunRecord, load_record, save_record, write_report

    rng = np.random.default_rng(1)
    brain = EyeArmBrain(('shoulder', 'elbow'))
    for i in range(8):
        brain.add_example('train' if i < 6 else 'test', rng.uniform(0, 1, (12, 16)),
                          [0.1 * i + 0.1, 0.5])
    brain.train('maxmin_alpha')
    brain.save(tmp_path / 'memory' / 'gen-000001')
    order = ['start-up', 'watch', 'train maxmin_alpha', 'follow', 'repeat', 'sleep', 'total']
    timings = {name: float(k + 1) for k, name in enumerate(order)}
    record = RunRecord('2d', tmp_path, tmp_path / 'memory' / 'gen-000001', None,
                       trained={'maxmin_alpha': {'epochs': 1, 'duration': 0.01}},
                       timings=timings)
    save_record(record)
    again = load_record(tmp_path)
    assert list(again.timings) == order
    old = os.umask(0o022)
    try:
        report, figures = write_report(again)
    finally:
        os.umask(old)
    lines = report.read_text().splitlines()
    header = next(i for i in range(lines.index('## Timings'), len(lines))
                  if lines[i].startswith('| step |'))
    table = [line.split('|')[1].strip() for line in lines[header + 2:]
             if line.startswith('| ')]
    assert table == order
    assert list(figures['timings']) == order
    for name in ('report.md', 'figures.json', 'run.json'):
        assert (tmp_path / name).stat().st_mode & 0o777 == 0o644, name


def test_report_gives_each_processs_cpu_time_largest_first_and_keeps_it_in_run_json(
        tmp_path):
    from eye_arm_nodes.cores.brain import EyeArmBrain
    from eye_arm_nodes.report.run_report import RunRecord, load_record, save_record, write_report

    brain = EyeArmBrain(('shoulder', 'elbow'))
    rng = np.random.default_rng(2)
    for i in range(8):
        brain.add_example('train' if i < 6 else 'test', rng.uniform(0, 1, (12, 16)),
                          [0.1 * i + 0.1, 0.5])
    brain.train('maxmin_alpha')
    brain.save(tmp_path / 'memory' / 'gen-000001')
    cpu = {'tinman': 3.0, 'human_overhead': 9.0, 'apprentice_scenario': 0.0, 'rtx_driver': 6.0}
    record = RunRecord('2d', tmp_path, tmp_path / 'memory' / 'gen-000001', None,
                       trained={'maxmin_alpha': {'epochs': 1, 'duration': 0.01}},
                       timings={'watch': 5.0, 'total': 12.0}, cpu_seconds=cpu)
    save_record(record)
    again = load_record(tmp_path)
    assert again.cpu_seconds == cpu
    report, figures = write_report(again)
    assert figures['cpu_seconds'] == cpu
    lines = report.read_text().splitlines()
    start = lines.index('## CPU time')
    assert 'used 18.0 s of CPU (user + system) in 12.0 s of wall time: 1.50 cores' in \
        lines[start + 2]
    rows = [line for line in lines[start:] if line.startswith('| ') and 'process' not in line]
    assert rows[:4] == ['| human_overhead | 9.0 | 50 % |', '| rtx_driver | 6.0 | 33 % |',
                        '| tinman | 3.0 | 17 % |', '| apprentice_scenario | 0.0 | 0 % |']
    # a run that measured nothing has no such section
    save_record(RunRecord('2d', tmp_path, tmp_path / 'memory' / 'gen-000001', None,
                          trained={'maxmin_alpha': {'epochs': 1, 'duration': 0.01}},
                          timings={'total': 1.0}))
    report, figures = write_report(load_record(tmp_path))
    assert '## CPU time' not in report.read_text() and 'cpu_seconds' not in figures


# ---------------------------------------------------------------------- live test, messages
def test_live_test_poses_are_the_held_out_teaching_poses_or_a_test_plan():
    from eye_arm_nodes.cores.tinman import live_test_poses
    teaching = np.arange(24.0).reshape(12, 2)
    # split_poses holds out round(linspace(12/6, 12 - 12/6, 3)) = poses 2, 6 and 10
    assert live_test_poses(teaching, 3, 0).tolist() == teaching[[2, 6, 10]].tolist()
    fresh = -np.arange(10.0).reshape(5, 2)
    assert live_test_poses(teaching, 3, 2, fresh).tolist() == fresh[:2].tolist()
    with pytest.raises(ValueError, match='no teaching pose is held out'):
        live_test_poses(teaching, 0, 0)
    with pytest.raises(ValueError, match='at least 6 poses is needed, got 5'):
        live_test_poses(teaching, 3, 6, fresh)
    with pytest.raises(ValueError, match='must be >= 0'):
        live_test_poses(teaching, 3, -1)


def test_reading_errors_per_joint_in_si_units():
    from eye_arm_nodes.cores.tinman import reading_errors
    readings = [[0.5, 0.5, 0.5], [0.6, 0.5, 0.25]]
    actual = [[0.5, 0.4, 0.5], [0.5, 0.5, 0.5]]
    e = reading_errors(['shoulder', 'elbow', 'z'], readings, actual)
    # hand-worked: shoulder errors 0 and 0.1 (x pi rad), elbow 0.1 and 0, z 0 and -0.25 x 0.6 m
    assert e['n'] == 2
    assert e['rmse'] == pytest.approx([0.1 * np.pi / np.sqrt(2), 0.1 * np.pi / np.sqrt(2),
                                       0.15 / np.sqrt(2)])
    assert e['max'] == pytest.approx([0.1 * np.pi, 0.1 * np.pi, 0.15])
    assert e['mean'] == pytest.approx([0.05 * np.pi, 0.05 * np.pi, -0.075])
    with pytest.raises(ValueError, match='must both be'):
        reading_errors(['shoulder', 'elbow'], readings, actual)
    with pytest.raises(ValueError, match="unknown joints \\['wrist'\\]"):
        reading_errors(['shoulder', 'wrist'], [[0.5, 0.5]], [[0.5, 0.5]])


def test_messages_count_and_convert_units():
    from eye_arm_nodes.cores.brain import counted, describe_known, si_text
    assert [counted(n, 'epoch') for n in (0, 1, 2)] == ['0 epochs', '1 epoch', '2 epochs']
    assert si_text(['shoulder', 'z'], [np.pi / 4, 0.01]) == 'shoulder 45.00 deg, z 10.00 mm'
    assert describe_known('klassic', []).startswith("unknown model kind 'klassic'; known kinds:")
    assert describe_known('classic', ['rbf']).startswith(
        "model 'classic' is not trained; trained: rbf. Train it first: ros2 service call "
        '/eye_arm/train')
    assert describe_known('rbf', ['rbf']) == ''


# ---------------------------------------------------------------------- bringup
def test_bringup_prints_state_changes_not_ticks():
    """A watch of 97 poses (each state seen three times, as at 5 Hz), a training and a
    follow of 300 frames: a line per tenth of the watch and per change of kind, no more."""
    from types import SimpleNamespace

    from eye_arm_nodes.cores.brain import counted
    from eye_arm_nodes.supervision.bringup import StateLines
    lines = StateLines()
    printed = []

    def see(**fields):
        state = SimpleNamespace(**{'behaviour': 'idle', 'progress': 0.0, 'age': 0,
                                   'n_train': 0, 'n_test': 0, 'model_kind': '',
                                   'follow_mode': 'open_loop', 'status': 'idle', **fields})
        for _ in range(3):
            line = lines.line(state)
            if line is not None:
                printed.append(line)

    see()
    see(behaviour='watch', status='watch: 97 poses, 9 held out')
    n_test = 0
    for i in range(97):
        n_test += i in (5, 16, 27, 38, 48, 59, 70, 81, 91)
        see(behaviour='watch', progress=i / 97, n_train=i + 1 - n_test, n_test=n_test,
            status=f'watch: pose {i + 1}/97 stored, {i + 1 - n_test}+{n_test} examples')
    see(behaviour='watch', progress=1.0, n_train=88, n_test=9, status='training maxmin_mbms')
    see(progress=1.0, n_train=88, n_test=9, model_kind='maxmin_mbms',
        status='trained maxmin_mbms: 1 epoch in 0.01 s; train RMSE shoulder 8.75 deg')
    for k in range(300):
        see(behaviour='follow', n_train=88, n_test=9, model_kind='maxmin_mbms',
            status=f'following (open_loop), {counted(k + 1, "command")}')
    see(n_train=88, n_test=9, model_kind='classic', status='follow ended: 300 commands')
    # idle; the watch's start, a line per tenth of its poses, its end (1.0, training); the
    # trained model; the follow's start; the model change
    watch = [line for line in printed if line.startswith('TINMAN watch')]
    tenths = sorted({int(i / 97 * 10) for i in range(97)})
    assert len(tenths) == 10
    assert len(watch) == 1 + len(tenths) + 1        # start, a line per tenth, the training
    assert [line for line in printed if 'following' in line] == [
        'TINMAN follow | age 0, 88+9 examples, model maxmin_mbms | '
        'following (open_loop), 1 command']
    assert printed[-1].endswith('model classic | follow ended: 300 commands')
    assert len(printed) == 1 + len(watch) + 1 + 1 + 1
    # examples added while idle (the main job's own calls) show by tens
    counted_lines = StateLines()
    shown = [counted_lines.line(SimpleNamespace(
        behaviour='idle', progress=0.0, age=0, n_train=n, n_test=0, model_kind='',
        follow_mode='open_loop', status='idle')) for n in range(25)]
    assert sum(line is not None for line in shown) == 3   # 0-9, 10-19, 20-24


def test_bringup_refuses_unknown_options_but_leaves_ros_args_to_ros(capsys):
    from eye_arm_nodes.supervision import bringup
    from eye_arm_nodes.supervision.graph_spec import split_ros_args
    with pytest.raises(SystemExit) as exit_info:
        bringup.main(['--bogus'])
    assert exit_info.value.code == 2
    assert 'unrecognized arguments: --bogus' in capsys.readouterr().err
    # what ros2 run appends is accepted (the bad --set then stops it before any start)
    with pytest.raises(SystemExit) as exit_info:
        bringup.main(['--set', 'nonsense', '--ros-args', '-r', '__node:=x', '--bogus'])
    assert exit_info.value.code == 2
    assert '--set takes NODE.PARAM=VALUE' in capsys.readouterr().err
    assert split_ros_args(['--ros-args', '-p', 'a:=1', '--', '--scenario', '3d']) == (
        ['--scenario', '3d'], ['--ros-args', '-p', 'a:=1', '--'])
    assert split_ros_args(['--respawn']) == (['--respawn'], [])


@pytest.mark.parametrize('name', ['eye_arm_nodes.cores.brain',
                                  'eye_arm_nodes.supervision.bringup',
                                  'eye_arm_nodes.supervision.graph_spec',
                                  'eye_arm_nodes.cores.memory',
                                  'eye_arm_nodes.cores.tinman.plans'])
def test_docstring_examples_run(name):
    import doctest
    import importlib
    result = doctest.testmod(importlib.import_module(name))
    assert result.failed == 0 and result.attempted > 0


def test_scenario_heartbeat_speaks_on_a_terminal_only_and_options_are_strict(capsys):
    from eye_arm_nodes.job.apprentice_scenario import Heartbeat, parse_args
    quiet, loud = Heartbeat('training classic', every=0.0, terminal=False), \
        Heartbeat('training classic', every=0.0, terminal=True)
    quiet()
    assert capsys.readouterr().out == ''
    loud()
    assert capsys.readouterr().out.startswith('[scenario] training classic: ')
    slow = Heartbeat('training rbf', every=3600.0, terminal=True)
    slow()
    assert capsys.readouterr().out == ''        # not before its period
    assert parse_args(['--poses', '12', '--ros-args', '-r', '__node:=x']).poses == 12
    with pytest.raises(SystemExit):
        parse_args(['--poses', '12', '--bogus'])
    assert 'unrecognized arguments: --bogus' in capsys.readouterr().err


def test_scenario_pose_plan_option_takes_tinmans_plans_only(capsys):
    from eye_arm_nodes.cores.tinman.plans import POSE_PLANS
    from eye_arm_nodes.job.apprentice_scenario import parse_args
    assert parse_args([]).pose_plan == 'thesis'
    for plan in POSE_PLANS:
        assert parse_args(['--pose-plan', plan]).pose_plan == plan
    with pytest.raises(SystemExit):
        parse_args(['--pose-plan', 'zigzag'])
    assert "invalid choice: 'zigzag'" in capsys.readouterr().err


def test_the_main_jobs_model_options_are_accepted_and_the_rbf_chooses_by_cv():
    """Every kind takes the options the main job trains it with (the neuron parses them the
    same way: numbers), and the RBF network then picks a blur per joint by its own CV."""
    from eye_arm_nodes.cores.brain import parse_options
    from eye_arm_nodes.job.apprentice_scenario import model_options
    from fuzzy_core.eye_arm import MODEL_KINDS, make_model
    for kind in MODEL_KINDS:
        options = model_options(kind, 50)
        parsed = parse_options(list(options), [float(v) for v in options.values()])
        make_model(kind, **parsed)
    assert model_options('classic', 50) == {'epochs': 50}
    rng = np.random.default_rng(1)
    # a dot moving along a row of a 12 x 16 eye; its column is the target
    X, Y = np.zeros((24, 192)), rng.uniform(0.05, 0.95, (24, 1))
    for i, y in enumerate(Y[:, 0]):
        X[i, 6 * 16 + int(round(y * 15))] = 1.0
    model = make_model('rbf', **parse_options(['select_by_cv'], [1.0]))
    model.fit(X, Y)
    assert model.chosen[0, 0] > 0, model.chosen   # (blur, width, ridge): the raw dot cannot
    # be interpolated between taught columns, a blurred one can
