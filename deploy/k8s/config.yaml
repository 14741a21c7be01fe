# The run's settings, read by every MuZero pod (envFrom). Change the preset or the paper's variant
# here, then restart the pods (`kubectl -n muzero rollout restart deployment,statefulset`). A
# learner resumes from its newest checkpoint; replay refuses a config whose observation or
# network shape differs from the games in Redis (new run: a new MUZERO_REDIS_PREFIX).
# A shared token (recommended across machines): kubectl -n muzero create secret generic
#   muzero-token --from-literal=token="$(openssl rand -hex 32)"   -- the pods read it if present.
apiVersion: v1
kind: ConfigMap
metadata:
  name: muzero-config
data:
  MUZERO_PRESET: cartpole
  MUZERO_SET: "reconstruction_weight=1 consistency_weight=1"
  MUZERO_BIND: 0.0.0.0
  MUZERO_REPLAY_ADDRESS: replay:50051
  MUZERO_LEARNER_ADDRESS: learner:50052
  MUZERO_REDIS_URL: redis://redis:6379/0
  MUZERO_REDIS_PREFIX: muzero
