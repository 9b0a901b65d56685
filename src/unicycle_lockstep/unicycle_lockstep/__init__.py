"""The lockstep protocol of the unicycle graph without ROS."""
