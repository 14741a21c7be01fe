# The whole system in one namespace:  kubectl apply -k deploy/k8s
# Scale self-play with `replicas` below (or `kubectl -n muzero scale deployment/actor --replicas=16`);
# pick the image with `images` (push it to a registry every node can pull from).
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: muzero
labels:
  - pairs:
      app.kubernetes.io/part-of: muzero
    includeSelectors: false
resources:
  - namespace.yaml
  - config.yaml
  - redis.yaml
  - replay.yaml
  - learner.yaml
  - evaluator.yaml
  - reanalyze.yaml
  - actor.yaml
# the learner's image and the other services' (the same build without PyTorch): a registry's
# names and a release's tag here, both together
images:
  - name: muzero-ssl
    newName: muzero-ssl
    newTag: latest
  - name: muzero-ssl-search
    newName: muzero-ssl-search
    newTag: latest
# Replay shards the same way: each replica of deployment/replay holds one slot (see replay.yaml);
# `count: 2` below (or `kubectl -n muzero scale deployment/replay --replicas=2`) runs two shards
replicas:
  - name: actor
    count: 8
  - name: replay
    count: 1
