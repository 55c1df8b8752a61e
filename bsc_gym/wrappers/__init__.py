"""Gymnasium wrappers around :mod:`bsc_gym.shared_control`. Not yet implemented."""
