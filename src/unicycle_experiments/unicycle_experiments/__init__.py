"""Campaigns and friction experiments of the unicycle robot."""
