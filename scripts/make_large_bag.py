#!/usr/bin/env python3
"""A long static IMU recording as a ROS 1 bag and its ROS 2 MCAP conversion, written by the
`rosbags` package (not by gyrolab), for benches/large_bag.sh.

    python3 scripts/make_large_bag.py OUT_DIR [--hours 8] [--rate 200]

writes OUT_DIR/imu.bag (one `sensor_msgs/Imu` topic, /imu, uncompressed chunks, as
`rosbag record` writes by default) and OUT_DIR/imu_mcap/ (`rosbags-convert` to a ROS 2 bag in
MCAP storage, CDR messages). The samples are six axes of white noise plus a bias random walk
(gyro N = 0.01 rad/s/sqrt(s), K = 1e-4 rad/s/s^(3/2); accel N = 0.002, K = 2e-5), seed 29, and
the header stamps are exactly 1/rate apart. Needs `pip install rosbags numpy` (tested with
rosbags 0.11.9, numpy 2.4).
"""

import argparse
import sys
from pathlib import Path

import numpy as np
from rosbags.convert import convert
from rosbags.rosbag1 import Writer
from rosbags.typesys import Stores, get_typestore


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("out", type=Path)
    ap.add_argument("--hours", type=float, default=8.0)
    ap.add_argument("--rate", type=float, default=200.0)
    a = ap.parse_args()
    n = int(round(a.hours * 3600 * a.rate))
    dt = 1.0 / a.rate
    rng = np.random.default_rng(29)
    # N/sqrt(dt) white, K*sqrt(dt) per-step random walk
    gyro = 0.01 / np.sqrt(dt) * rng.standard_normal((n, 3)) + np.cumsum(
        1e-4 * np.sqrt(dt) * rng.standard_normal((n, 3)), axis=0
    )
    accel = 0.002 / np.sqrt(dt) * rng.standard_normal((n, 3)) + np.cumsum(
        2e-5 * np.sqrt(dt) * rng.standard_normal((n, 3)), axis=0
    )
    accel[:, 2] += 9.81
    store = get_typestore(Stores.ROS1_NOETIC)
    t = store.types
    Imu, Header, Time = t["sensor_msgs/msg/Imu"], t["std_msgs/msg/Header"], t["builtin_interfaces/msg/Time"]
    Quat, Vec3 = t["geometry_msgs/msg/Quaternion"], t["geometry_msgs/msg/Vector3"]
    zeros9 = np.zeros(9)
    a.out.mkdir(parents=True, exist_ok=True)
    bag = a.out / "imu.bag"
    bag.unlink(missing_ok=True)
    t0_ns = 1_700_000_000 * 10**9
    step_ns = int(round(1e9 / a.rate))
    with Writer(bag) as w:
        conn = w.add_connection("/imu", Imu.__msgtype__, typestore=store)
        for i in range(n):
            ns = t0_ns + i * step_ns
            msg = Imu(
                header=Header(seq=i, stamp=Time(sec=ns // 10**9, nanosec=ns % 10**9), frame_id="imu"),
                orientation=Quat(x=0.0, y=0.0, z=0.0, w=1.0),
                orientation_covariance=zeros9,
                angular_velocity=Vec3(x=gyro[i, 0], y=gyro[i, 1], z=gyro[i, 2]),
                angular_velocity_covariance=zeros9,
                linear_acceleration=Vec3(x=accel[i, 0], y=accel[i, 1], z=accel[i, 2]),
                linear_acceleration_covariance=zeros9,
            )
            w.write(conn, ns, store.serialize_ros1(msg, Imu.__msgtype__))
            if i % 500_000 == 0:
                print(f"{i}/{n}", file=sys.stderr)
    dst = a.out / "imu_mcap"
    if dst.exists():
        for f in dst.iterdir():
            f.unlink()
        dst.rmdir()
    convert(
        srcs=[bag],
        dst=dst,
        dst_storage="mcap",
        dst_version=8,
        compress=None,
        compress_mode="file",
        default_typestore=store,
        typestore=None,
        exclude_topics=[],
        include_topics=[],
        exclude_msgtypes=[],
        include_msgtypes=[],
    )
    print(f"wrote {bag} and {dst} ({n} messages)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
