from google.protobuf.internal import containers as _containers
from google.protobuf import descriptor as _descriptor
from google.protobuf import message as _message
from collections.abc import Iterable as _Iterable, Mapping as _Mapping
from typing import ClassVar as _ClassVar, Optional as _Optional, Union as _Union

DESCRIPTOR: _descriptor.FileDescriptor

class Tensor(_message.Message):
    __slots__ = ("dtype", "shape", "data")
    DTYPE_FIELD_NUMBER: _ClassVar[int]
    SHAPE_FIELD_NUMBER: _ClassVar[int]
    DATA_FIELD_NUMBER: _ClassVar[int]
    dtype: str
    shape: _containers.RepeatedScalarFieldContainer[int]
    data: bytes
    def __init__(self, dtype: _Optional[str] = ..., shape: _Optional[_Iterable[int]] = ..., data: _Optional[bytes] = ...) -> None: ...

class NamedTensor(_message.Message):
    __slots__ = ("name", "tensor")
    NAME_FIELD_NUMBER: _ClassVar[int]
    TENSOR_FIELD_NUMBER: _ClassVar[int]
    name: str
    tensor: Tensor
    def __init__(self, name: _Optional[str] = ..., tensor: _Optional[_Union[Tensor, _Mapping]] = ...) -> None: ...

class ConfigFingerprint(_message.Message):
    __slots__ = ("env_id", "observation_shape", "action_count", "state_dim", "hidden", "reward_support_size", "value_support_size", "unroll_steps", "td_steps", "discount", "bootstrap_from_target_network", "support_space")
    ENV_ID_FIELD_NUMBER: _ClassVar[int]
    OBSERVATION_SHAPE_FIELD_NUMBER: _ClassVar[int]
    ACTION_COUNT_FIELD_NUMBER: _ClassVar[int]
    STATE_DIM_FIELD_NUMBER: _ClassVar[int]
    HIDDEN_FIELD_NUMBER: _ClassVar[int]
    REWARD_SUPPORT_SIZE_FIELD_NUMBER: _ClassVar[int]
    VALUE_SUPPORT_SIZE_FIELD_NUMBER: _ClassVar[int]
    UNROLL_STEPS_FIELD_NUMBER: _ClassVar[int]
    TD_STEPS_FIELD_NUMBER: _ClassVar[int]
    DISCOUNT_FIELD_NUMBER: _ClassVar[int]
    BOOTSTRAP_FROM_TARGET_NETWORK_FIELD_NUMBER: _ClassVar[int]
    SUPPORT_SPACE_FIELD_NUMBER: _ClassVar[int]
    env_id: str
    observation_shape: _containers.RepeatedScalarFieldContainer[int]
    action_count: int
    state_dim: int
    hidden: _containers.RepeatedScalarFieldContainer[int]
    reward_support_size: int
    value_support_size: int
    unroll_steps: int
    td_steps: int
    discount: float
    bootstrap_from_target_network: bool
    support_space: str
    def __init__(self, env_id: _Optional[str] = ..., observation_shape: _Optional[_Iterable[int]] = ..., action_count: _Optional[int] = ..., state_dim: _Optional[int] = ..., hidden: _Optional[_Iterable[int]] = ..., reward_support_size: _Optional[int] = ..., value_support_size: _Optional[int] = ..., unroll_steps: _Optional[int] = ..., td_steps: _Optional[int] = ..., discount: _Optional[float] = ..., bootstrap_from_target_network: _Optional[bool] = ..., support_space: _Optional[str] = ...) -> None: ...

class Game(_message.Message):
    __slots__ = ("game_key", "observations", "actions", "rewards", "policies", "root_values", "terminated", "bootstrap_value", "weights_version", "training_step", "actor_id")
    GAME_KEY_FIELD_NUMBER: _ClassVar[int]
    OBSERVATIONS_FIELD_NUMBER: _ClassVar[int]
    ACTIONS_FIELD_NUMBER: _ClassVar[int]
    REWARDS_FIELD_NUMBER: _ClassVar[int]
    POLICIES_FIELD_NUMBER: _ClassVar[int]
    ROOT_VALUES_FIELD_NUMBER: _ClassVar[int]
    TERMINATED_FIELD_NUMBER: _ClassVar[int]
    BOOTSTRAP_VALUE_FIELD_NUMBER: _ClassVar[int]
    WEIGHTS_VERSION_FIELD_NUMBER: _ClassVar[int]
    TRAINING_STEP_FIELD_NUMBER: _ClassVar[int]
    ACTOR_ID_FIELD_NUMBER: _ClassVar[int]
    game_key: str
    observations: Tensor
    actions: Tensor
    rewards: Tensor
    policies: Tensor
    root_values: Tensor
    terminated: bool
    bootstrap_value: float
    weights_version: int
    training_step: int
    actor_id: str
    def __init__(self, game_key: _Optional[str] = ..., observations: _Optional[_Union[Tensor, _Mapping]] = ..., actions: _Optional[_Union[Tensor, _Mapping]] = ..., rewards: _Optional[_Union[Tensor, _Mapping]] = ..., policies: _Optional[_Union[Tensor, _Mapping]] = ..., root_values: _Optional[_Union[Tensor, _Mapping]] = ..., terminated: _Optional[bool] = ..., bootstrap_value: _Optional[float] = ..., weights_version: _Optional[int] = ..., training_step: _Optional[int] = ..., actor_id: _Optional[str] = ...) -> None: ...

class AddGamesRequest(_message.Message):
    __slots__ = ("fingerprint", "games")
    FINGERPRINT_FIELD_NUMBER: _ClassVar[int]
    GAMES_FIELD_NUMBER: _ClassVar[int]
    fingerprint: ConfigFingerprint
    games: _containers.RepeatedCompositeFieldContainer[Game]
    def __init__(self, fingerprint: _Optional[_Union[ConfigFingerprint, _Mapping]] = ..., games: _Optional[_Iterable[_Union[Game, _Mapping]]] = ...) -> None: ...

class AddGamesResponse(_message.Message):
    __slots__ = ("stored", "duplicates")
    STORED_FIELD_NUMBER: _ClassVar[int]
    DUPLICATES_FIELD_NUMBER: _ClassVar[int]
    stored: int
    duplicates: int
    def __init__(self, stored: _Optional[int] = ..., duplicates: _Optional[int] = ...) -> None: ...

class SampleBatchRequest(_message.Message):
    __slots__ = ("fingerprint", "batch_size", "max_wait_s")
    FINGERPRINT_FIELD_NUMBER: _ClassVar[int]
    BATCH_SIZE_FIELD_NUMBER: _ClassVar[int]
    MAX_WAIT_S_FIELD_NUMBER: _ClassVar[int]
    fingerprint: ConfigFingerprint
    batch_size: int
    max_wait_s: float
    def __init__(self, fingerprint: _Optional[_Union[ConfigFingerprint, _Mapping]] = ..., batch_size: _Optional[int] = ..., max_wait_s: _Optional[float] = ...) -> None: ...

class Batch(_message.Message):
    __slots__ = ("observations", "actions", "target_rewards", "target_values", "target_policies", "mask", "policy_mask", "weights", "position_ids", "target_mask", "target_steps", "bootstrap_observations", "bootstrap_discounts")
    OBSERVATIONS_FIELD_NUMBER: _ClassVar[int]
    ACTIONS_FIELD_NUMBER: _ClassVar[int]
    TARGET_REWARDS_FIELD_NUMBER: _ClassVar[int]
    TARGET_VALUES_FIELD_NUMBER: _ClassVar[int]
    TARGET_POLICIES_FIELD_NUMBER: _ClassVar[int]
    MASK_FIELD_NUMBER: _ClassVar[int]
    POLICY_MASK_FIELD_NUMBER: _ClassVar[int]
    WEIGHTS_FIELD_NUMBER: _ClassVar[int]
    POSITION_IDS_FIELD_NUMBER: _ClassVar[int]
    TARGET_MASK_FIELD_NUMBER: _ClassVar[int]
    TARGET_STEPS_FIELD_NUMBER: _ClassVar[int]
    BOOTSTRAP_OBSERVATIONS_FIELD_NUMBER: _ClassVar[int]
    BOOTSTRAP_DISCOUNTS_FIELD_NUMBER: _ClassVar[int]
    observations: Tensor
    actions: Tensor
    target_rewards: Tensor
    target_values: Tensor
    target_policies: Tensor
    mask: Tensor
    policy_mask: Tensor
    weights: Tensor
    position_ids: Tensor
    target_mask: Tensor
    target_steps: Tensor
    bootstrap_observations: Tensor
    bootstrap_discounts: Tensor
    def __init__(self, observations: _Optional[_Union[Tensor, _Mapping]] = ..., actions: _Optional[_Union[Tensor, _Mapping]] = ..., target_rewards: _Optional[_Union[Tensor, _Mapping]] = ..., target_values: _Optional[_Union[Tensor, _Mapping]] = ..., target_policies: _Optional[_Union[Tensor, _Mapping]] = ..., mask: _Optional[_Union[Tensor, _Mapping]] = ..., policy_mask: _Optional[_Union[Tensor, _Mapping]] = ..., weights: _Optional[_Union[Tensor, _Mapping]] = ..., position_ids: _Optional[_Union[Tensor, _Mapping]] = ..., target_mask: _Optional[_Union[Tensor, _Mapping]] = ..., target_steps: _Optional[_Union[Tensor, _Mapping]] = ..., bootstrap_observations: _Optional[_Union[Tensor, _Mapping]] = ..., bootstrap_discounts: _Optional[_Union[Tensor, _Mapping]] = ...) -> None: ...

class SampleBatchResponse(_message.Message):
    __slots__ = ("ready", "reason", "batch", "priority_total", "positions", "sampled_priorities")
    READY_FIELD_NUMBER: _ClassVar[int]
    REASON_FIELD_NUMBER: _ClassVar[int]
    BATCH_FIELD_NUMBER: _ClassVar[int]
    PRIORITY_TOTAL_FIELD_NUMBER: _ClassVar[int]
    POSITIONS_FIELD_NUMBER: _ClassVar[int]
    SAMPLED_PRIORITIES_FIELD_NUMBER: _ClassVar[int]
    ready: bool
    reason: str
    batch: Batch
    priority_total: float
    positions: int
    sampled_priorities: Tensor
    def __init__(self, ready: _Optional[bool] = ..., reason: _Optional[str] = ..., batch: _Optional[_Union[Batch, _Mapping]] = ..., priority_total: _Optional[float] = ..., positions: _Optional[int] = ..., sampled_priorities: _Optional[_Union[Tensor, _Mapping]] = ...) -> None: ...

class UpdatePrioritiesRequest(_message.Message):
    __slots__ = ("fingerprint", "position_ids", "priorities")
    FINGERPRINT_FIELD_NUMBER: _ClassVar[int]
    POSITION_IDS_FIELD_NUMBER: _ClassVar[int]
    PRIORITIES_FIELD_NUMBER: _ClassVar[int]
    fingerprint: ConfigFingerprint
    position_ids: Tensor
    priorities: Tensor
    def __init__(self, fingerprint: _Optional[_Union[ConfigFingerprint, _Mapping]] = ..., position_ids: _Optional[_Union[Tensor, _Mapping]] = ..., priorities: _Optional[_Union[Tensor, _Mapping]] = ...) -> None: ...

class UpdatePrioritiesResponse(_message.Message):
    __slots__ = ("updated",)
    UPDATED_FIELD_NUMBER: _ClassVar[int]
    updated: int
    def __init__(self, updated: _Optional[int] = ...) -> None: ...

class ReanalysisRequest(_message.Message):
    __slots__ = ("fingerprint", "training_step")
    FINGERPRINT_FIELD_NUMBER: _ClassVar[int]
    TRAINING_STEP_FIELD_NUMBER: _ClassVar[int]
    fingerprint: ConfigFingerprint
    training_step: int
    def __init__(self, fingerprint: _Optional[_Union[ConfigFingerprint, _Mapping]] = ..., training_step: _Optional[int] = ...) -> None: ...

class ReanalysisGame(_message.Message):
    __slots__ = ("found", "game_id", "observations", "training_step", "reason", "enabled", "policies")
    FOUND_FIELD_NUMBER: _ClassVar[int]
    GAME_ID_FIELD_NUMBER: _ClassVar[int]
    OBSERVATIONS_FIELD_NUMBER: _ClassVar[int]
    TRAINING_STEP_FIELD_NUMBER: _ClassVar[int]
    REASON_FIELD_NUMBER: _ClassVar[int]
    ENABLED_FIELD_NUMBER: _ClassVar[int]
    POLICIES_FIELD_NUMBER: _ClassVar[int]
    found: bool
    game_id: int
    observations: Tensor
    training_step: int
    reason: str
    enabled: bool
    policies: Tensor
    def __init__(self, found: _Optional[bool] = ..., game_id: _Optional[int] = ..., observations: _Optional[_Union[Tensor, _Mapping]] = ..., training_step: _Optional[int] = ..., reason: _Optional[str] = ..., enabled: _Optional[bool] = ..., policies: _Optional[_Union[Tensor, _Mapping]] = ...) -> None: ...

class UpdateTargetsRequest(_message.Message):
    __slots__ = ("fingerprint", "game_id", "policies", "root_values", "bootstrap_value", "training_step")
    FINGERPRINT_FIELD_NUMBER: _ClassVar[int]
    GAME_ID_FIELD_NUMBER: _ClassVar[int]
    POLICIES_FIELD_NUMBER: _ClassVar[int]
    ROOT_VALUES_FIELD_NUMBER: _ClassVar[int]
    BOOTSTRAP_VALUE_FIELD_NUMBER: _ClassVar[int]
    TRAINING_STEP_FIELD_NUMBER: _ClassVar[int]
    fingerprint: ConfigFingerprint
    game_id: int
    policies: Tensor
    root_values: Tensor
    bootstrap_value: float
    training_step: int
    def __init__(self, fingerprint: _Optional[_Union[ConfigFingerprint, _Mapping]] = ..., game_id: _Optional[int] = ..., policies: _Optional[_Union[Tensor, _Mapping]] = ..., root_values: _Optional[_Union[Tensor, _Mapping]] = ..., bootstrap_value: _Optional[float] = ..., training_step: _Optional[int] = ...) -> None: ...

class UpdateTargetsResponse(_message.Message):
    __slots__ = ("updated", "stale")
    UPDATED_FIELD_NUMBER: _ClassVar[int]
    STALE_FIELD_NUMBER: _ClassVar[int]
    updated: bool
    stale: bool
    def __init__(self, updated: _Optional[bool] = ..., stale: _Optional[bool] = ...) -> None: ...

class StatsRequest(_message.Message):
    __slots__ = ()
    def __init__(self) -> None: ...

class ReplayStats(_message.Message):
    __slots__ = ("games", "positions", "games_added_total", "positions_added_total", "batches_sampled_total", "samples_per_insert", "priority_total")
    GAMES_FIELD_NUMBER: _ClassVar[int]
    POSITIONS_FIELD_NUMBER: _ClassVar[int]
    GAMES_ADDED_TOTAL_FIELD_NUMBER: _ClassVar[int]
    POSITIONS_ADDED_TOTAL_FIELD_NUMBER: _ClassVar[int]
    BATCHES_SAMPLED_TOTAL_FIELD_NUMBER: _ClassVar[int]
    SAMPLES_PER_INSERT_FIELD_NUMBER: _ClassVar[int]
    PRIORITY_TOTAL_FIELD_NUMBER: _ClassVar[int]
    games: int
    positions: int
    games_added_total: int
    positions_added_total: int
    batches_sampled_total: int
    samples_per_insert: float
    priority_total: float
    def __init__(self, games: _Optional[int] = ..., positions: _Optional[int] = ..., games_added_total: _Optional[int] = ..., positions_added_total: _Optional[int] = ..., batches_sampled_total: _Optional[int] = ..., samples_per_insert: _Optional[float] = ..., priority_total: _Optional[float] = ...) -> None: ...

class GetWeightsRequest(_message.Message):
    __slots__ = ("fingerprint", "since_version", "max_wait_s")
    FINGERPRINT_FIELD_NUMBER: _ClassVar[int]
    SINCE_VERSION_FIELD_NUMBER: _ClassVar[int]
    MAX_WAIT_S_FIELD_NUMBER: _ClassVar[int]
    fingerprint: ConfigFingerprint
    since_version: int
    max_wait_s: float
    def __init__(self, fingerprint: _Optional[_Union[ConfigFingerprint, _Mapping]] = ..., since_version: _Optional[int] = ..., max_wait_s: _Optional[float] = ...) -> None: ...

class WeightsResponse(_message.Message):
    __slots__ = ("updated", "version", "step", "training_step", "tensors")
    UPDATED_FIELD_NUMBER: _ClassVar[int]
    VERSION_FIELD_NUMBER: _ClassVar[int]
    STEP_FIELD_NUMBER: _ClassVar[int]
    TRAINING_STEP_FIELD_NUMBER: _ClassVar[int]
    TENSORS_FIELD_NUMBER: _ClassVar[int]
    updated: bool
    version: int
    step: int
    training_step: int
    tensors: _containers.RepeatedCompositeFieldContainer[NamedTensor]
    def __init__(self, updated: _Optional[bool] = ..., version: _Optional[int] = ..., step: _Optional[int] = ..., training_step: _Optional[int] = ..., tensors: _Optional[_Iterable[_Union[NamedTensor, _Mapping]]] = ...) -> None: ...

class RewardCurveRequest(_message.Message):
    __slots__ = ()
    def __init__(self) -> None: ...

class EvaluationPoint(_message.Message):
    __slots__ = ("training_step", "weights_version", "reward", "wall_s")
    TRAINING_STEP_FIELD_NUMBER: _ClassVar[int]
    WEIGHTS_VERSION_FIELD_NUMBER: _ClassVar[int]
    REWARD_FIELD_NUMBER: _ClassVar[int]
    WALL_S_FIELD_NUMBER: _ClassVar[int]
    training_step: int
    weights_version: int
    reward: float
    wall_s: float
    def __init__(self, training_step: _Optional[int] = ..., weights_version: _Optional[int] = ..., reward: _Optional[float] = ..., wall_s: _Optional[float] = ...) -> None: ...

class RewardCurve(_message.Message):
    __slots__ = ("points",)
    POINTS_FIELD_NUMBER: _ClassVar[int]
    points: _containers.RepeatedCompositeFieldContainer[EvaluationPoint]
    def __init__(self, points: _Optional[_Iterable[_Union[EvaluationPoint, _Mapping]]] = ...) -> None: ...
