"""Task environments (DESIGN.md: World/Task split). No task has landed yet.

Each task registers its ids in :mod:`bsc_gym.registration`.
"""
