"""ROS bag import end to end, with bags written by Debian's python3-rosbag from a simulated run:
 - uncompressed, lz4 and bz2 bags import to the source run: depth and amplitude pixels equal,
   colour JPEG bytes equal, wheel ticks and steering equal, ground truth within 1e-9, the same
   calibration; slam_offline on the import gives the source run's trajectory;
 - nav_msgs/Odometry instead of ticks: the same poses, the ATE within 10 % of the ticks run;
 - bad bags (truncated, no depth topic, an unknown encoding, NaN in a pose, repeated stamps)
   are clear errors naming the topic and the message, and nothing is written;
 - slam_offline --rosbag-out writes a bag python3-rosbag reads: message counts, frames, stamps.
Usage: rosbag_import_test.py BIN_DIR (the build's bin/); run by ctest."""
import array
import json
import math
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import unittest

import rosbag
import rospy
import yaml
from geometry_msgs.msg import PoseStamped, TransformStamped
from sensor_msgs.msg import CameraInfo, CompressedImage, Image, JointState
from nav_msgs.msg import Odometry
from tf2_msgs.msg import TFMessage

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))
import png_decode  # noqa: E402

BIN = None
RUN = None  # a short simulated corridor run, made once
TMP = tempfile.mkdtemp(prefix='rosbag-test-')


def read_bytes(path):
    with open(path, 'rb') as f:
        return f.read()


def load_yaml(path):
    with open(path) as f:
        return yaml.safe_load(f)


def png_raw(path):
    """A PNG file -> (width, height, bytes per pixel, raw bytes)."""
    w, h, bpp, _, raw = png_decode.png_raw(read_bytes(path))
    return w, h, bpp, raw


def mono16_le(path):
    """A 16-bit grey PNG as little-endian bytes (ROS 16UC1, is_bigendian 0); 8-bit ones widened."""
    w, h, bpp, raw = png_raw(path)
    values = array.array('H')
    if bpp == 2:
        values.frombytes(raw)
        if sys.byteorder == 'little':
            values.byteswap()  # PNG stores big-endian
    else:
        values.extend(raw)
    return w, h, values.tobytes()


def read_index(run, name):
    rows = []
    with open(os.path.join(run, name)) as f:
        for line in f:
            if line.strip() and not line.startswith('#'):
                rows.append(line.split())
    return rows


def stamp(t):
    return rospy.Time.from_sec(float(t))


def camera_info(k, frame, t):
    m = CameraInfo()
    m.header.stamp, m.header.frame_id = stamp(t), frame
    m.width, m.height = k['width_px'], k['height_px']
    m.distortion_model = 'plumb_bob'
    m.D = list(k['distortion_k1_k2_p1_p2_k3'])
    m.K = [k['fx_px'], 0, k['cx_px'], 0, k['fy_px'], k['cy_px'], 0, 0, 1]
    return m


def transform(parent, child, pose, t):
    m = TransformStamped()
    m.header.stamp, m.header.frame_id, m.child_frame_id = stamp(t), parent, child
    (m.transform.translation.x, m.transform.translation.y, m.transform.translation.z) = pose['translation_m']
    q = pose['quaternion_xyzw']
    (m.transform.rotation.x, m.transform.rotation.y, m.transform.rotation.z, m.transform.rotation.w) = q
    return m


def ackermann_poses(run, cfg):
    """The wheel odometry of the run's ticks as poses (x, y, yaw) per encoder line: exact arcs of
    the Ackermann model (frontend/wheel_odometry.h), what a robot's odometry node would publish."""
    w = cfg['wheels']
    mpt_l = 2 * math.pi * w['left_wheel_radius_m'] / w['ticks_per_revolution']
    mpt_r = 2 * math.pi * w['right_wheel_radius_m'] / w['ticks_per_revolution']
    rows = read_index(run, 'odometry.txt')
    x = y = yaw = 0.0
    out = [(rows[0][0], x, y, yaw)]
    for a, b in zip(rows, rows[1:]):
        d = 0.5 * ((int(b[1]) - int(a[1])) * mpt_l + (int(b[2]) - int(a[2])) * mpt_r)
        phi = d * math.tan(0.5 * (float(a[3]) + float(b[3]))) / w['wheelbase_m']
        dx, dy = (d, 0.0) if abs(phi) < 1e-12 else (d * math.sin(phi) / phi, d * (1 - math.cos(phi)) / phi)
        x, y = x + math.cos(yaw) * dx - math.sin(yaw) * dy, y + math.sin(yaw) * dx + math.cos(yaw) * dy
        yaw += phi
        out.append((b[0], x, y, yaw))
    return out


def write_bag(run, path, compression='none', gt_type='pose', mutate=None, odometry=None):
    """The run as a robot's bag: /tof/depth (16UC1), /tof/amplitude, /rgb/image/compressed (JPEG
    bytes as recorded), CameraInfo beside each, /joint_states (wheel angles + steering), or with
    odometry='zero'/'twist' nav_msgs/Odometry on /odom instead (no covariance / a twist
    covariance), /tf_static (the mounts), ground truth on /groundtruth. mutate(topic, msg, index)
    may damage one message (or return None to drop it)."""
    with open(os.path.join(run, 'run.yaml')) as f:
        cfg = yaml.safe_load(f)
    tpr = cfg['wheels']['ticks_per_revolution']
    bag = rosbag.Bag(path, 'w', compression=compression)

    def write(topic, msg, t, i):
        if mutate:
            msg = mutate(topic, msg, i)
        if msg is not None:  # recorded 1 ms after its stamp (librosbag refuses record time 0)
            bag.write(topic, msg, stamp(float(t) + 0.001))

    write('/tf_static', TFMessage([transform('base_link', 'tof_optical', cfg['T_base_cam'], 0),
                                   transform('tof_optical', 'rgb_optical', cfg['T_cam_rgb'], 0)]), 0, 0)
    amplitude = {row[0]: row[1] for row in read_index(run, 'amplitude.txt')}
    for i, (t, rel) in enumerate(read_index(run, 'depth.txt')):
        w, h, data = mono16_le(os.path.join(run, rel))
        img = Image(encoding='16UC1', width=w, height=h, step=2 * w, is_bigendian=0, data=data)
        img.header.stamp, img.header.frame_id = stamp(t), 'tof_optical'
        write('/tof/depth', img, t, i)
        write('/tof/camera_info', camera_info(cfg['tof']['intrinsics'], 'tof_optical', t), t, i)
        if t in amplitude:
            w, h, data = mono16_le(os.path.join(run, amplitude[t]))
            amp = Image(encoding='16UC1', width=w, height=h, step=2 * w, is_bigendian=0, data=data)
            amp.header.stamp, amp.header.frame_id = stamp(t), 'tof_optical'
            write('/tof/amplitude', amp, t, i)
    for i, (t, rel) in enumerate(read_index(run, 'rgb.txt')):
        img = CompressedImage(format='jpeg', data=read_bytes(os.path.join(run, rel)))
        img.header.stamp, img.header.frame_id = stamp(t), 'rgb_optical'
        write('/rgb/image/compressed', img, t, i)
        write('/rgb/camera_info', camera_info(cfg['rgb']['intrinsics'], 'rgb_optical', t), t, i)
    for i, (t, x, y, yaw) in enumerate(ackermann_poses(run, cfg) if odometry else []):
        m = Odometry(child_frame_id='base_link')
        m.header.stamp, m.header.frame_id = stamp(t), 'odom'
        m.pose.pose.position.x, m.pose.pose.position.y = x, y
        m.pose.pose.orientation.z, m.pose.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
        if odometry == 'twist':
            m.twist.covariance = [0.01 if r == c else 0.0 for r in range(6) for c in range(6)]
        write('/odom', m, t, i)
    for i, row in enumerate([] if odometry else read_index(run, 'odometry.txt')):
        js = JointState(name=['rear_left_wheel', 'rear_right_wheel', 'front_steering'])
        js.header.stamp = stamp(row[0])
        js.position = [int(row[1]) * 2 * math.pi / tpr, int(row[2]) * 2 * math.pi / tpr, float(row[3])]
        write('/joint_states', js, row[0], i)
    for i, row in enumerate(read_index(run, 'groundtruth.txt')):
        if gt_type == 'pose':
            m = PoseStamped()
            pose = m.pose
        else:
            m = Odometry()
            pose = m.pose.pose
        m.header.stamp, m.header.frame_id = stamp(row[0]), 'world'
        (pose.position.x, pose.position.y, pose.position.z) = map(float, row[1:4])
        (pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w) = map(float, row[4:8])
        write('/groundtruth', m, row[0], i)
    bag.close()
    return path


def run_import(bag, dst, *extra):
    args = [BIN + '/run_import', '--format', 'rosbag', bag, dst,
            '--calibration', os.path.join(RUN, 'run.yaml'), '--landmarks', os.path.join(RUN, 'landmarks.yaml')]
    return subprocess.run(args + list(extra), capture_output=True, text=True, timeout=300)


def make_run():
    global RUN
    if RUN is None:
        RUN = os.path.join(TMP, 'corridor')
        subprocess.run([BIN + '/tofslam_simulate', '--scenario', 'corridor_loop', '--seed', '2',
                        '--duration', '8', '--out', RUN], check=True, capture_output=True)
    return RUN


def slam_ate(run, out, *sets):
    args = [BIN + '/slam_offline', run, '--out', out, '--set', 'window.max_solve_time_s=100']
    for s in sets:
        args += ['--set', s]
    subprocess.run(args, check=True, capture_output=True, timeout=600)
    with open(os.path.join(out, 'report.json')) as f:
        return json.load(f)['ate_rmse_m']


def trajectory(run, out):
    subprocess.run([BIN + '/slam_offline', run, '--out', out, '--set', 'window.max_solve_time_s=100'],
                   check=True, capture_output=True, timeout=600)
    with open(os.path.join(out, 'trajectory.tum')) as f:
        return f.read()


class RosbagImportTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        make_run()

    def assert_same_run(self, dst):
        for index in ('depth.txt', 'amplitude.txt', 'rgb.txt'):
            src_rows, dst_rows = read_index(RUN, index), read_index(dst, index)
            self.assertEqual([r[0] for r in src_rows], [r[0] for r in dst_rows], index)
            for (_, a), (_, b) in zip(src_rows, dst_rows):
                if index == 'rgb.txt':
                    self.assertEqual(read_bytes(os.path.join(RUN, a)), read_bytes(os.path.join(dst, b)))
                else:
                    self.assertEqual(mono16_le(os.path.join(RUN, a)), mono16_le(os.path.join(dst, b)), a)
        self.assertEqual(read_index(RUN, 'odometry.txt'), read_index(dst, 'odometry.txt'))
        gt_src, gt_dst = read_index(RUN, 'groundtruth.txt'), read_index(dst, 'groundtruth.txt')
        self.assertEqual(len(gt_src), len(gt_dst))
        for a, b in zip(gt_src, gt_dst):
            for x, y in zip(a, b):
                self.assertAlmostEqual(float(x), float(y), delta=1e-9)
        src_cfg, dst_cfg = (load_yaml(os.path.join(d, 'run.yaml')) for d in (RUN, dst))
        for key in ('tof', 'rgb', 'wheels', 'groundtruth_frame'):
            self.assertEqual(src_cfg[key], dst_cfg[key], key)
        for key in ('T_base_cam', 'T_cam_rgb'):
            for field in ('translation_m', 'quaternion_xyzw'):
                for x, y in zip(src_cfg[key][field], dst_cfg[key][field]):
                    self.assertAlmostEqual(x, y, delta=1e-9)

    def test_bags_import_to_the_source_run_and_give_its_trajectory(self):
        want = trajectory(RUN, os.path.join(TMP, 'slam-src'))
        for compression in ('none', 'lz4', 'bz2'):
            with self.subTest(compression=compression):
                bag = write_bag(RUN, os.path.join(TMP, 'run-%s.bag' % compression), compression)
                dst = os.path.join(TMP, 'import-%s' % compression)
                r = run_import(bag, dst)
                self.assertEqual(r.returncode, 0, r.stderr)
                self.assertIn('depth frames (/tof/depth)', r.stdout)
                self.assert_same_run(dst)
                if compression == 'lz4':
                    self.assertEqual(trajectory(dst, os.path.join(TMP, 'slam-lz4')), want)

    def test_exported_bag_reads_back_in_python_rosbag(self):
        out, bag_path = os.path.join(TMP, 'slam-export'), os.path.join(TMP, 'estimate.bag')
        subprocess.run([BIN + '/slam_offline', RUN, '--out', out, '--rosbag-out', bag_path, '--mode', 'kf'],
                       check=True, capture_output=True, timeout=600)
        frames = [float(r[0]) for r in read_index(out, 'trajectory.tum')]
        keyframes = read_index(out, 'keyframes.tum')
        with open(os.path.join(out, 'report.json')) as f:
            report = json.load(f)
        with rosbag.Bag(bag_path) as bag:
            info = bag.get_type_and_topic_info().topics
            self.assertEqual(info['/tofslam/odometry'].message_count, len(frames))
            self.assertEqual(info['/tf'].message_count, len(frames))
            self.assertEqual(info['/tofslam/odometry'].msg_type, 'nav_msgs/Odometry')
            for topic in ('/tofslam/path', '/tofslam/map_cloud', '/tofslam/map_markers'):
                self.assertEqual(info[topic].message_count, 1, topic)
            stamps = [m.header.stamp.to_sec() for _, m, _ in bag.read_messages('/tofslam/odometry')]
            for a, b in zip(stamps, frames):
                self.assertAlmostEqual(a, b, delta=1e-6)
            _, odom, _ = next(bag.read_messages('/tofslam/odometry'))
            self.assertEqual((odom.header.frame_id, odom.child_frame_id), ('map', 'base_link'))
            _, path, _ = next(bag.read_messages('/tofslam/path'))
            self.assertEqual(len(path.poses), len(keyframes))
            last = keyframes[-1]
            self.assertAlmostEqual(path.poses[-1].pose.position.x, float(last[1]), delta=1e-6)
            _, cloud, _ = next(bag.read_messages('/tofslam/map_cloud'))
            self.assertEqual(cloud.width * cloud.height, report['map']['occupied_voxels'])
            self.assertEqual([f.name for f in cloud.fields], ['x', 'y', 'z', 'rgb'])
            _, markers, _ = next(bag.read_messages('/tofslam/map_markers'))
            self.assertEqual(len(markers.markers[0].points), report['map']['occupied_voxels'])
            self.assertEqual(markers.markers[0].header.frame_id, 'map')

    def test_tum_rgbd_layout_needs_no_flags(self):
        """TUM RGB-D bags: 32FC1 metres (NaN where there is no measurement), rgb8 colour,
        CameraInfo beside each image topic, /tf."""
        bag_path, dst = os.path.join(TMP, 'tum.bag'), os.path.join(TMP, 'import-tum')
        w, h, frames = 8, 6, 5
        with rosbag.Bag(bag_path, 'w') as bag:
            for k in range(frames):
                t = 1305031102.0 + k / 30.0
                depth = [float('nan') if (x + y + k) % 7 == 0 else 0.5 + 0.01 * x + 0.1 * y + 0.001 * k
                         for y in range(h) for x in range(w)]
                d = Image(encoding='32FC1', width=w, height=h, step=4 * w, is_bigendian=0,
                          data=struct.pack('<%df' % len(depth), *depth))
                d.header.stamp, d.header.frame_id = stamp(t), '/openni_depth_optical_frame'
                c = Image(encoding='rgb8', width=w, height=h, step=3 * w,
                          data=bytes((3 * i + k) % 256 for i in range(3 * w * h)))
                c.header.stamp, c.header.frame_id = stamp(t + 0.01), '/openni_rgb_optical_frame'
                k_info = {'width_px': w, 'height_px': h, 'fx_px': 10.0, 'fy_px': 10.0, 'cx_px': 3.5,
                          'cy_px': 2.5, 'distortion_k1_k2_p1_p2_k3': [0, 0, 0, 0, 0]}
                for topic, m in (('/camera/depth/image', d), ('/camera/rgb/image_color', c),
                                 ('/camera/depth/camera_info', camera_info(k_info, d.header.frame_id, t)),
                                 ('/camera/rgb/camera_info', camera_info(k_info, c.header.frame_id, t))):
                    bag.write(topic, m, stamp(t + 0.02))
                mocap = transform('/world', '/kinect', {'translation_m': [1.0 + 0.1 * k, 2.0, 1.5],
                                                        'quaternion_xyzw': [0, 0, 0, 1]}, t)
                other = transform('/kinect', '/openni_camera', {'translation_m': [0, 0, 0.1],
                                                                'quaternion_xyzw': [0, 0, 0, 1]}, t)
                bag.write('/tf', TFMessage([other, mocap]), stamp(t + 0.02))
        r = subprocess.run([BIN + '/run_import', '--format', 'rosbag', bag_path, dst],
                           capture_output=True, text=True, timeout=120)
        self.assertEqual(r.returncode, 0, r.stderr)
        cfg = load_yaml(os.path.join(dst, 'run.yaml'))
        self.assertEqual(cfg['tof']['depth_scale_per_m'], 5000)
        self.assertEqual(cfg['tof']['intrinsics']['fx_px'], 10.0)
        self.assertAlmostEqual(cfg['tof']['rate_hz'], 30.0, delta=0.01)
        rows = read_index(dst, 'depth.txt')
        self.assertEqual(len(rows), frames)
        self.assertAlmostEqual(float(rows[0][0]), 1305031102.0, delta=1e-6)
        _, _, values = mono16_le(os.path.join(dst, rows[2][1]))
        got = array.array('H')
        got.frombytes(values)
        for y in range(h):
            for x in range(w):
                want = 0 if (x + y + 2) % 7 == 0 else round((0.5 + 0.01 * x + 0.1 * y + 0.002) * 5000)
                self.assertLessEqual(abs(got[y * w + x] - want), 1, (x, y))
        colour = read_index(dst, 'rgb.txt')
        self.assertEqual(len(colour), frames)
        _, _, bpp, pixels = png_raw(os.path.join(dst, colour[1][1]))
        self.assertEqual(pixels, bytes((3 * i + 1) % 256 for i in range(3 * w * h)))
        self.assertFalse(os.path.exists(os.path.join(dst, 'groundtruth.txt')))

        # Ground truth from /tf: the motion-capture transforms /world -> /kinect.
        dst_tf = os.path.join(TMP, 'import-tum-tf')
        r = subprocess.run([BIN + '/run_import', '--format', 'rosbag', bag_path, dst_tf,
                            '--groundtruth-tf', 'world:/kinect', '--groundtruth-is-camera'],
                           capture_output=True, text=True, timeout=120)
        self.assertEqual(r.returncode, 0, r.stderr)
        gt = read_index(dst_tf, 'groundtruth.txt')
        self.assertEqual(len(gt), frames)
        self.assertAlmostEqual(float(gt[3][1]), 1.3, delta=1e-9)
        self.assertEqual(load_yaml(os.path.join(dst_tf, 'run.yaml'))['groundtruth_frame'], 'cam')
        r = subprocess.run([BIN + '/run_import', '--format', 'rosbag', bag_path, dst_tf + '-x',
                            '--groundtruth-tf', 'world:base_link'], capture_output=True, text=True, timeout=120)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn('/tf has no transform world -> base_link', r.stderr)
        self.assertFalse(os.path.exists(dst_tf + '-x'))

    def test_slam_live_replays_a_bag(self):
        bag = write_bag(RUN, os.path.join(TMP, 'live.bag'), 'lz4')
        out = os.path.join(TMP, 'live-out')
        # A temporary directory of its own: other tests' replays (ctest runs two at a time) leave
        # theirs in the system's while they run.
        tmpdir = os.path.join(TMP, 'live-tmp')
        os.makedirs(tmpdir)
        r = subprocess.run([BIN + '/slam_live', '--source', 'rosbag:' + bag, '--rate', '1', '--out', out,
                            '--no-status', '--calibration', os.path.join(RUN, 'run.yaml'),
                            '--landmarks', os.path.join(RUN, 'landmarks.yaml')],
                           capture_output=True, text=True, timeout=600, env=dict(os.environ, TMPDIR=tmpdir))
        self.assertEqual(r.returncode, 0, r.stderr)
        # Live runs may drop frames on a loaded machine: the poses are of a subset of the frames.
        stamps = [r[0] for r in read_index(out, 'trajectory.tum')]
        self.assertGreater(len(stamps), 5)
        self.assertTrue(set(stamps) <= set(r[0] for r in read_index(RUN, 'depth.txt')))
        with open(os.path.join(out, 'report.json')) as f:
            report = json.load(f)
        self.assertLess(report['ate_rmse_m'], 0.1)
        self.assertEqual(os.listdir(tmpdir), [])  # the replay's staging folder is gone

    def test_odometry_ground_truth_and_chosen_topics(self):
        bag = write_bag(RUN, os.path.join(TMP, 'odom-gt.bag'), gt_type='odometry')
        dst = os.path.join(TMP, 'import-odom-gt')
        # Odometry topics are not taken as ground truth unless named.
        r = run_import(bag, dst, '--groundtruth-topic', '/groundtruth', '--depth-topic', '/tof/depth')
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(len(read_index(dst, 'groundtruth.txt')), len(read_index(RUN, 'groundtruth.txt')))

    def test_odometry_messages_instead_of_ticks(self):
        """nav_msgs/Odometry (the ticks' wheel odometry as poses) -> odometry_increments.txt: the
        same poses, and slam_offline within 10 % of the ticks run's ATE (both without estimating
        the wheel calibration, which only ticks can: reported poses carry no wheel model)."""
        bag = write_bag(RUN, os.path.join(TMP, 'odom.bag'), odometry='zero')
        dst = os.path.join(TMP, 'import-odom')
        r = run_import(bag, dst)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn('odometry poses (/odom)', r.stdout)
        self.assertFalse(os.path.exists(os.path.join(dst, 'odometry.txt')))
        self.assertNotIn('wheels', load_yaml(os.path.join(dst, 'run.yaml')))
        rows = read_index(dst, 'odometry_increments.txt')
        with open(os.path.join(RUN, 'run.yaml')) as f:
            want = ackermann_poses(RUN, yaml.safe_load(f))
        self.assertEqual(len(rows), len(want))
        x = y = yaw = 0.0
        for row, (t, wx, wy, wyaw) in zip(rows, want):
            self.assertEqual(len(row), 8)  # no covariance given: none written
            dx, dy = float(row[1]), float(row[2])
            x, y = x + math.cos(yaw) * dx - math.sin(yaw) * dy, y + math.sin(yaw) * dx + math.cos(yaw) * dy
            yaw += 2 * math.atan2(float(row[6]), float(row[7]))
            self.assertEqual(row[0], t)
            self.assertAlmostEqual(x, wx, delta=1e-9)
            self.assertAlmostEqual(y, wy, delta=1e-9)
        ticks_ate = slam_ate(RUN, os.path.join(TMP, 'slam-ticks'),
                             'window.estimate_odometry_calibration=false')
        odom_ate = slam_ate(dst, os.path.join(TMP, 'slam-odom'))
        print('ATE ticks %.4f m, Odometry messages %.4f m' % (ticks_ate, odom_ate))
        self.assertLessEqual(odom_ate, 1.1 * ticks_ate)

        # A real (twist) covariance becomes the increments' variances: 0.01 m^2/s^2 * dt.
        twist = write_bag(RUN, os.path.join(TMP, 'odom-twist.bag'), odometry='twist')
        dst = os.path.join(TMP, 'import-odom-twist')
        self.assertEqual(run_import(twist, dst).returncode, 0)
        rows = read_index(dst, 'odometry_increments.txt')
        self.assertEqual(len(rows[1]), 14)
        dt = float(rows[1][0]) - float(rows[0][0])
        self.assertAlmostEqual(float(rows[1][8]), 0.01 * dt, delta=1e-12)

    def assert_clear_error(self, bag, dst, *words, extra=()):
        r = run_import(bag, dst, *extra)
        self.assertNotEqual(r.returncode, 0)
        for w in (bag,) + words:
            self.assertIn(w, r.stderr)
        self.assertFalse(os.path.exists(dst), 'a failed import wrote ' + dst)
        self.assertEqual([p for p in os.listdir(TMP) if '.partial-' in p], [])
        self.assertNotIn('Traceback', r.stderr)

    def test_bad_bags_are_clear_errors_and_write_nothing(self):
        good = write_bag(RUN, os.path.join(TMP, 'good.bag'))
        truncated = os.path.join(TMP, 'truncated.bag')
        data = read_bytes(good)
        with open(truncated, 'wb') as f:
            f.write(data[:len(data) // 2])
        self.assert_clear_error(truncated, os.path.join(TMP, 'out-truncated'))
        # A record length librosbag would allocate (4 GiB) is refused before it opens the bag.
        huge = os.path.join(TMP, 'huge-header.bag')
        with open(huge, 'wb') as f:
            f.write(data[:13] + b'\xf0\xff\xff\xff' + data[17:])
        self.assert_clear_error(huge, os.path.join(TMP, 'out-huge'), 'byte 13:', 'runs past the end')
        # A damaged record inside an lz4 chunk (a fuzzer's find: librosbag read past its buffer):
        # the check decompresses the chunk and walks its records too.
        lz4_damaged = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'fuzz', 'corpus',
                                   'rosbag', 'lz4-chunk-damaged-record.bag')
        self.assert_clear_error(lz4_damaged, os.path.join(TMP, 'out-lz4-damaged'), 'byte 10596:',
                                'points outside its chunk')

        no_depth = write_bag(RUN, os.path.join(TMP, 'no-depth.bag'),
                             mutate=lambda topic, m, i: None if topic == '/tof/depth' else m)
        self.assert_clear_error(no_depth, os.path.join(TMP, 'out-no-depth'), 'no depth image topic',
                                '/rgb/image/compressed (sensor_msgs/CompressedImage)')

        def bad_encoding(topic, m, i):
            if topic == '/tof/depth' and i == 3:
                m.encoding = 'yuv422'
            return m
        self.assert_clear_error(write_bag(RUN, os.path.join(TMP, 'encoding.bag'), mutate=bad_encoding),
                                os.path.join(TMP, 'out-encoding'), 'topic /tof/depth message 3', 'yuv422')

        def nan_pose(topic, m, i):
            if topic == '/groundtruth' and i == 5:
                m.pose.pose.position.x = float('nan')
            return m
        self.assert_clear_error(write_bag(RUN, os.path.join(TMP, 'nan.bag'), gt_type='odometry', mutate=nan_pose),
                                os.path.join(TMP, 'out-nan'), 'topic /groundtruth message 5', 'not finite',
                                extra=('--groundtruth-topic', '/groundtruth'))

        def nan_odometry(topic, m, i):
            if topic == '/odom' and i == 7:
                m.pose.pose.orientation.w = float('nan')
            return m
        self.assert_clear_error(write_bag(RUN, os.path.join(TMP, 'nan-odom.bag'), odometry='zero',
                                          mutate=nan_odometry),
                                os.path.join(TMP, 'out-nan-odom'), 'topic /odom message 7', 'not finite')

        def repeated_stamp(topic, m, i):
            if topic == '/joint_states' and i == 10:
                m.header.stamp = rospy.Time.from_sec(0.05)
            return m
        self.assert_clear_error(write_bag(RUN, os.path.join(TMP, 'stamps.bag'), mutate=repeated_stamp),
                                os.path.join(TMP, 'out-stamps'), 'topic /joint_states message 10', 'not after')


if __name__ == '__main__':
    BIN = sys.argv.pop(1)
    try:
        unittest.main(verbosity=2)
    finally:
        shutil.rmtree(TMP, ignore_errors=True)
