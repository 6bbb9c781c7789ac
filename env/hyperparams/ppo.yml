# RL Baselines3 Zoo hyperparameters of the shipped PPO recipe (ultraspine train --algo ppo):
#   python -m rl_zoo3.train --algo ppo --env ultraspine/Bend2D-v0 --gym-packages ultraspine \
#       --conf-file env/hyperparams/ppo.yml
# Generated from ultraspine.cli (PPO_DEFAULTS and the recipe beside it) by `make zoo-hyperparams`;
# env/tests/test_zoo.py checks it is current and that rl_zoo3 trains with it.
# What makes it work where Zoo's generic PPO defaults learn worse than a zero action: 8
# environments, observations and rewards normalised (VecNormalize, statistics saved in
# <run>/<env>/vecnormalize.pkl) and a small initial exploration noise (log_std_init = -1).
# Zoo takes environment kwargs on its command line only; the shipped action modes are:
#   ultraspine/Bend2D-v0: --env-kwargs action_mode:"'normalized'"
#   ultraspine/Bend3D-v0: --env-kwargs action_mode:"'residual'"
ultraspine/Bend2D-v0:
  n_envs: 8
  n_timesteps: !!float 3000000
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_obs': 10.0, 'gamma': 0.99}"
  n_steps: 512
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: !!float 0.0003
  policy_kwargs: "dict(log_std_init=-1.0)"
ultraspine/Bend3D-v0:
  n_envs: 8
  n_timesteps: !!float 3000000
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_obs': 10.0, 'gamma': 0.99}"
  n_steps: 512
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: !!float 0.0003
  policy_kwargs: "dict(log_std_init=-1.0)"
