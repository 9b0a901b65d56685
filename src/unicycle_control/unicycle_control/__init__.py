"""Controllers of the unicycle robot: pure numerical cores (numpy/scipy, no rclpy)."""
