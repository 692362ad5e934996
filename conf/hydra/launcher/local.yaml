# Local parallel multiruns with joblib (2 cores here):
#   python -m pipeline.simulate -m hydra/launcher=local experiment=s2_run1 controller.kp=1,2,4
# (equivalent to hydra/launcher=joblib with n_jobs fixed to 2)
defaults:
  - joblib

n_jobs: 2
