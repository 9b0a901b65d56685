"""Benchmarks of the unicycle robot (make bench); nothing imports it."""
