"""Training: one run folder (:mod:`~skillchain.training.run`) serves every trainer — skills
with SAC (:mod:`~skillchain.training.skill`), the task level with PPO or flat SAC
(:mod:`~skillchain.training.task`) and reset-free pairs (:mod:`~skillchain.training.reset_free`).
"""
