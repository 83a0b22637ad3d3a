"""Writes small IMU logs with third-party writers, for tests/imu_formats.rs:
  rosbags_lz4.bag, rosbags_bz2.bag   ROS 1 bags, chunks compressed by rosbags 0.11.9 (lz4 as roslz4)
  mcap_lz4.mcap                      MCAP with lz4 chunks, CDR sensor_msgs/msg/Imu, by mcap 1.6.0
                                     (serialised by rosbags' typestore)
The values are a deterministic function of the message index (same as the Rust test's `val`).
Run: pip install rosbags==0.11.9 mcap==1.6.0; python3 tests/data/imu/make_fixtures.py
"""
from pathlib import Path

from mcap.writer import CompressionType, Writer as McapWriter
from rosbags.rosbag1 import Writer as Bag1Writer
from rosbags.typesys import Stores, get_typestore

HERE = Path(__file__).parent
N = 200
T0 = 1_700_000_000_000_000_000
DT = 5_000_000


def val(i, k):
    return ((i * 7 + k * 13) % 101) * 1e-3 - 0.05 + k


def imu(ts, i):
    Imu = ts.types['sensor_msgs/msg/Imu']
    Header = ts.types['std_msgs/msg/Header']
    Time = ts.types['builtin_interfaces/msg/Time']
    Quat = ts.types['geometry_msgs/msg/Quaternion']
    Vec3 = ts.types['geometry_msgs/msg/Vector3']
    import numpy as np
    t = T0 + i * DT
    return Imu(
        header=Header(stamp=Time(sec=t // 10**9, nanosec=t % 10**9), frame_id='imu_link', **(
            {'seq': i} if 'seq' in Header.__dataclass_fields__ else {})),
        orientation=Quat(x=0.0, y=0.0, z=0.0, w=1.0),
        orientation_covariance=np.zeros(9),
        angular_velocity=Vec3(x=val(i, 0), y=val(i, 1), z=val(i, 2)),
        angular_velocity_covariance=np.zeros(9),
        linear_acceleration=Vec3(x=val(i, 3), y=val(i, 4), z=val(i, 5) + 9.8),
        linear_acceleration_covariance=np.zeros(9),
    )


def bag(name, comp):
    ts = get_typestore(Stores.ROS1_NOETIC)
    p = HERE / name
    p.unlink(missing_ok=True)
    w = Bag1Writer(p)
    w.set_compression(comp)
    w.chunk_threshold = 4096
    with w:
        conn = w.add_connection('/imu', 'sensor_msgs/msg/Imu', typestore=ts)
        for i in range(N):
            w.write(conn, T0 + i * DT + 1_000_000, ts.serialize_ros1(imu(ts, i), 'sensor_msgs/msg/Imu'))


def mcap_lz4(name):
    ts = get_typestore(Stores.ROS2_HUMBLE)
    p = HERE / name
    with open(p, 'wb') as f:
        w = McapWriter(f, compression=CompressionType.LZ4, chunk_size=4096)
        w.start(profile='ros2', library='mcap 1.6.0')
        sid = w.register_schema('sensor_msgs/msg/Imu', 'ros2msg', b'')
        cid = w.register_channel('/imu', 'cdr', sid)
        for i in range(N):
            t = T0 + i * DT
            w.add_message(cid, log_time=t + 1_000_000, publish_time=t, sequence=i,
                          data=ts.serialize_cdr(imu(ts, i), 'sensor_msgs/msg/Imu'))
        w.finish()


bag('rosbags_lz4.bag', Bag1Writer.CompressionFormat.LZ4)
bag('rosbags_bz2.bag', Bag1Writer.CompressionFormat.BZ2)
mcap_lz4('mcap_lz4.mcap')
for f in sorted(HERE.glob('*.bag')) + sorted(HERE.glob('*.mcap')):
    print(f.name, f.stat().st_size)
