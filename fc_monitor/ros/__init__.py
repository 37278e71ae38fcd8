"""The ROS 2 adapters: the live node and the message conversions (rclpy only here)."""
