"""Simulation environments: the PyBullet env (`jueying`), its terrains, disturbances, filters
and reward terms, and many envs stepped in worker processes (`vec_env`). Their settings
(`EnvConfig`, the terrain specs) are in mlpcpg.settings, torch- and physics-free.
"""
