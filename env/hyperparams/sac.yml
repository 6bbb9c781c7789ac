# RL Baselines3 Zoo hyperparameters of the shipped SAC recipe (ultraspine train --algo sac):
#   python -m rl_zoo3.train --algo sac --env ultraspine/Bend2D-v0 --gym-packages ultraspine \
#       --conf-file env/hyperparams/sac.yml
# Generated from ultraspine.cli (SAC_DEFAULTS and the recipe beside it) by `make zoo-hyperparams`;
# env/tests/test_zoo.py checks it is current and that rl_zoo3 trains with it.
# 4 environments with one gradient step per vector step, observations and rewards
# normalised (VecNormalize, statistics saved in <run>/<env>/vecnormalize.pkl), 64-unit
# layers and an entropy coefficient tuned from 0.001 (from SB3's 1.0 the policy first
# maximises its entropy with bang-bang corrections). n_timesteps is the first stage;
# the shipped policies add a second one at lr 1e-4 (mk/env.mk, train-<task>-sac).
# Zoo takes environment kwargs on its command line only; the shipped action modes are:
#   ultraspine/Bend2D-v0: --env-kwargs action_mode:"'residual'"
#   ultraspine/Bend3D-v0: --env-kwargs action_mode:"'residual'"
ultraspine/Bend2D-v0:
  n_envs: 4
  n_timesteps: !!float 800000
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_obs': 10.0, 'gamma': 0.99}"
  learning_rate: !!float 0.0003
  buffer_size: 1000000
  learning_starts: 10000
  batch_size: 256
  gamma: 0.99
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  ent_coef: 'auto_0.001'
  policy_kwargs: "dict(net_arch=[64, 64])"
ultraspine/Bend3D-v0:
  n_envs: 4
  n_timesteps: !!float 800000
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_obs': 10.0, 'gamma': 0.99}"
  learning_rate: !!float 0.0003
  buffer_size: 1000000
  learning_starts: 10000
  batch_size: 256
  gamma: 0.99
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  ent_coef: 'auto_0.001'
  policy_kwargs: "dict(net_arch=[64, 64])"
