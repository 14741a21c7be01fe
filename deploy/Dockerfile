# Two images from one recipe, the services' (every one of them but the learner searches with
# arrays and never imports PyTorch) and the learner's, which adds PyTorch:
#   docker build -f deploy/Dockerfile --target search -t muzero-ssl-search .   # replay, actor, evaluator, reanalyze
#   docker build -f deploy/Dockerfile -t muzero-ssl .                          # the learner (and every service)
#   docker run --rm muzero-ssl learner --help
# CPU torch by default. A CUDA build takes PyTorch's CUDA wheel index, and optionally a CUDA base
# image (any base with Python 3.11, or an Ubuntu 22.04 one where apt installs it):
#   docker build -f deploy/Dockerfile -t muzero-ssl:cuda \
#     --build-arg TORCH_INDEX_URL=https://download.pytorch.org/whl/cu128 \
#     --build-arg BASE_IMAGE=nvidia/cuda:12.8.1-cudnn-runtime-ubuntu22.04 .
# Without a registry (`muzero images`): BASE_IMAGE is a Debian image made by debootstrap and
# deploy/wheelhouse/ holds every dependency's wheel, so the build reaches no network at all.
ARG BASE_IMAGE=python:3.11-slim-bookworm

FROM ${BASE_IMAGE} AS base
ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    DEBIAN_FRONTEND=noninteractive
# Python 3.11 from the distribution when the base image has none (CUDA runtime images)
# hadolint ignore=DL3008
RUN if ! command -v python3.11 >/dev/null 2>&1; then \
      apt-get update \
      && apt-get install -y --no-install-recommends python3.11 python3.11-venv ca-certificates \
      && rm -rf /var/lib/apt/lists/*; \
    fi

FROM base AS build
ARG TORCH_INDEX_URL=https://download.pytorch.org/whl/cpu
# Wheels built on the host (`muzero images`); with any there, pip installs from them alone
# (--no-index) and no compiler is needed. Without, the folder holds only its README.
COPY deploy/wheelhouse/ /wheels/
# Compilers only here, for a dependency without a wheel on this platform (box2d needs swig);
# the final image copies the virtual environment and none of these.
# hadolint ignore=DL3008
RUN if ls /wheels/*.whl >/dev/null 2>&1; then \
      echo "deploy/wheelhouse has wheels: installing offline, no compilers needed"; \
    else \
      apt-get update \
      && apt-get install -y --no-install-recommends build-essential swig \
      && if ! command -v python3.11-config >/dev/null 2>&1; then \
           apt-get install -y --no-install-recommends python3.11-dev; \
         fi \
      && rm -rf /var/lib/apt/lists/*; \
    fi
RUN python3.11 -m venv /opt/venv
ENV PATH=/opt/venv/bin:$PATH
WORKDIR /src
# torch (with what it needs) into a folder of its own, which only the learner's image adds: a
# layer that only a changed wheelhouse rebuilds
RUN if ls /wheels/*.whl >/dev/null 2>&1; then \
      pip install --no-compile --no-index --find-links /wheels --target /opt/torch torch==2.13.0; \
    else \
      pip install --no-compile --index-url "${TORCH_INDEX_URL}" --target /opt/torch torch==2.13.0; \
    fi \
    && rm -rf /opt/torch/bin
# every dependency of pyproject.toml but torch, and setuptools upgraded (torch needs a recent
# one; the venv's own is ensurepip's), in one layer that a changed wheelhouse or pyproject.toml
# rebuilds
COPY pyproject.toml ./
RUN python -c "import tomllib; print('\n'.join(d for d in tomllib.load(open('pyproject.toml', 'rb'))['project']['dependencies'] if not d.startswith('torch')))" > /tmp/requirements.txt \
    && if ls /wheels/*.whl >/dev/null 2>&1; then \
      pip install --no-index --find-links /wheels --upgrade setuptools -r /tmp/requirements.txt; \
    else \
      pip install --upgrade setuptools -r /tmp/requirements.txt; \
    fi
# what the venv has already goes out of torch's folder (one copy of each distribution in the
# learner's image); byte code compiled now (the images run read-only as 10001) under the path
# torch will have there, except torch's Python 3.12-only tests
RUN python -c "import importlib.metadata as m, pathlib; root = pathlib.Path('/opt/torch'); key = lambda d: d.metadata['Name'].lower().replace('_', '-'); have = {key(d) for d in m.distributions()}; twice = {d.metadata['Name']: d for d in m.distributions(path=[str(root)]) if key(d) in have}; [(root / f).unlink(missing_ok=True) for d in twice.values() for f in d.files or []]; print('in the venv already:', sorted(twice))" \
    && find /opt/torch -type d -empty -delete \
    && python -m compileall -q -x '/torch/testing/_internal/py31[2-9]' \
         -s /opt/torch -p /opt/venv/lib/python3.11/site-packages /opt/torch
COPY README.md ./
COPY muzero_core ./muzero_core
COPY muzero_cli ./muzero_cli
COPY muzero_research ./muzero_research
COPY services ./services
COPY muzero_bench ./muzero_bench
# the project itself, its dependencies already there (torch is not looked for)
RUN if ls /wheels/*.whl >/dev/null 2>&1; then \
      pip install --no-index --find-links /wheels --no-deps .; \
    else \
      pip install --no-deps .; \
    fi \
    && python -m compileall -q /opt/venv/lib

# what both images run: the venv without torch, the user, the health check, the settings
FROM base AS runtime
RUN groupadd --system --gid 10001 muzero \
    && useradd --system --uid 10001 --gid muzero --home-dir /home/muzero --create-home \
       --shell /usr/sbin/nologin muzero \
    && mkdir -p /data/checkpoints /data/out \
    && chown -R muzero:muzero /data
COPY --from=build /opt/venv /opt/venv
# HEALTHCHECK: the gRPC health service of this container's service, on MUZERO_GRPC_PORT or on
# the service's default port (read from the command line of process 1).
# hadolint ignore=SC2016
RUN printf '%s\n' \
      '#!/bin/sh' \
      'port="${MUZERO_GRPC_PORT:-}"' \
      'if [ -z "$port" ]; then' \
      '  case " $(tr "\0" " " < /proc/1/cmdline) " in' \
      '    *" serve learner "*) port=50052 ;;' \
      '    *" serve evaluator "*) port=50053 ;;' \
      '    *" serve actor "*) port=50054 ;;' \
      '    *" serve reanalyze "*) port=50055 ;;' \
      '    *) port=50051 ;;' \
      '  esac' \
      'fi' \
      'if [ -n "${MUZERO_TLS_CERT:-}" ]; then' \
      '  set -- --tls-ca "${MUZERO_TLS_CA:-$MUZERO_TLS_CERT}"' \
      'fi' \
      'exec muzero health --address "127.0.0.1:${port}" --timeout 5 "$@"' \
      > /usr/local/bin/muzero-healthcheck \
    && chmod 0755 /usr/local/bin/muzero-healthcheck
ENV PATH=/opt/venv/bin:$PATH \
    MUZERO_BIND=0.0.0.0 \
    MUZERO_CHECKPOINT_DIR=/data/checkpoints \
    MUZERO_OUT=/data/out \
    NUMBA_CACHE_DIR=/tmp/numba-cache \
    MPLCONFIGDIR=/tmp/matplotlib
WORKDIR /data
EXPOSE 50051 50052 50053 50054 50055 9101 9102 9103 9104 9105
HEALTHCHECK --interval=15s --timeout=8s --start-period=180s --retries=4 CMD ["muzero-healthcheck"]
STOPSIGNAL SIGTERM
ENTRYPOINT ["muzero", "serve"]
CMD ["--help"]

# Numba compiles the search when a process first runs it, which costs every container of a stack
# its first tens of seconds at once; one tiny training run (it needs torch: the runtime with it,
# in this throwaway stage) leaves the compiled code in a cache that both images copy. Its
# source files are the runtime's own, so the cache holds for them (a mount over /tmp, as in
# deploy/k8s/, only hides it: they compile again).
FROM runtime AS warm-up
COPY --from=build /opt/torch /opt/torch
RUN PYTHONPATH=/opt/torch MPLCONFIGDIR=/tmp/matplotlib muzero train cartpole \
      --steps 1 --quiet --out /tmp/warm-up --set num_simulations=2 --set num_envs=2 --set batch_size=4 \
      --set unroll_steps=2 --set td_steps=2 --set min_replay_positions=8 --set max_episode_steps=20 \
      --set eval_episodes=1

# replay, actors, the evaluator and reanalysis: half the learner's image
FROM runtime AS search
COPY --from=warm-up --chown=10001:10001 /tmp/numba-cache /tmp/numba-cache
USER 10001:10001

# the learner's (and any service's): the search image and PyTorch
FROM search AS learner
COPY --from=build /opt/torch /opt/venv/lib/python3.11/site-packages
