"""Writes the fuzz_rosbag seed corpus (test/fuzz/corpus/rosbag/): two tiny bags (uncompressed and
lz4) with what the import reads: 4x3 16UC1 depth, CameraInfo, /tf_static, PoseStamped ground
truth and (in the uncompressed one) nav_msgs/Odometry. Most of a bag's bytes are the message
definitions in its connection records. Usage: /usr/bin/python3 test/fuzz/make_rosbag_seed.py"""
import os
import struct

import rosbag
import rospy
from geometry_msgs.msg import PoseStamped, TransformStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import CameraInfo, Image
from tf2_msgs.msg import TFMessage

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'corpus', 'rosbag')

for name, compression, with_odometry in (('seed.bag', 'none', True), ('seed-lz4.bag', 'lz4', False)):
    with rosbag.Bag(os.path.join(OUT, name), 'w', compression=compression) as bag:
        t0 = rospy.Time.from_sec(10.0)
        mount = TransformStamped()
        mount.header.stamp, mount.header.frame_id, mount.child_frame_id = t0, 'base_link', 'tof'
        mount.transform.rotation.w = 1.0
        bag.write('/tf_static', TFMessage([mount]), t0)
        for k in range(2):
            t = rospy.Time.from_sec(10.0 + 0.1 * k)
            img = Image(encoding='16UC1', width=4, height=3, step=8, is_bigendian=0,
                        data=struct.pack('<12H', *[1000 + 10 * i + k for i in range(12)]))
            img.header.stamp, img.header.frame_id = t, 'tof'
            info = CameraInfo(width=4, height=3, distortion_model='plumb_bob', D=[0.0] * 5,
                              K=[5.0, 0, 1.5, 0, 5.0, 1.0, 0, 0, 1])
            info.header = img.header
            gt = PoseStamped()
            gt.header.stamp, gt.header.frame_id = t, 'world'
            gt.pose.orientation.w = 1.0
            odom = Odometry(child_frame_id='base_link')
            odom.header.stamp, odom.header.frame_id = t, 'odom'
            odom.pose.pose.position.x = 0.01 * k
            odom.pose.pose.orientation.w = 1.0
            for topic, m in (('/tof/depth', img), ('/tof/camera_info', info), ('/pose', gt)) + \
                    ((('/odom', odom),) if with_odometry else ()):
                bag.write(topic, m, t)
