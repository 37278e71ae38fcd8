"""``fc-monitor run``: start the live ROS 2 node (same as ``ros2 run fc_monitor monitor``)."""

import argparse
from typing import Any


def add_parser(sub: Any) -> None:
    """Register the sub-command."""
    p = sub.add_parser('run', help='run the live ROS 2 node',
                       description='Run the fc_monitor node until Ctrl-C or SIGTERM. '
                                   'Further ROS arguments go after --ros-args.')
    p.add_argument('--config', metavar='PATH',
                   help='model file (YAML); default: config/omae2011_consistent.yaml')
    p.add_argument('--params-file', metavar='PATH',
                   help='node parameters (YAML), e.g. config/fc_monitor.yaml')
    p.add_argument('ros_args', nargs=argparse.REMAINDER,
                   help='--ros-args ... passed to the node')
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Start the node with the options turned into ROS arguments."""
    from fc_monitor.ros.node import main      # rclpy only for this command

    ros_args = list(args.ros_args)
    if ros_args and ros_args[0] == '--':
        ros_args = ros_args[1:]
    extra = []
    if args.config:
        extra += ['-p', f'model_file:={args.config}']
    if args.params_file:
        extra += ['--params-file', args.params_file]
    if extra:
        if '--ros-args' not in ros_args:
            ros_args.append('--ros-args')
        ros_args += extra
    return main(['fc-monitor'] + ros_args)
