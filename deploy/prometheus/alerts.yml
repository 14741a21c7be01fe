# Alerts for a training run. Prometheus evaluates them (see its /alerts page); to be notified,
# point an Alertmanager at it (`alerting:` in prometheus.yml). Thresholds are starting points
# for CartPole-sized runs: tune the windows to your run's speed.
groups:
  - name: muzero
    rules:
      - alert: MuZeroServiceDown
        expr: up{job=~"replay|learner|evaluator|actor|reanalyze"} == 0
        for: 2m
        labels:
          severity: warning
        annotations:
          summary: "{{ $labels.job }} at {{ $labels.instance }} does not answer /metrics"
          description: "Prometheus has failed to scrape {{ $labels.instance }} for 2 minutes."

      - alert: MuZeroLearnerMissing
        expr: absent(up{job="learner"} == 1)
        for: 5m
        labels:
          severity: critical
        annotations:
          summary: "No learner has been up for 5 minutes"
          description: "Nothing trains: the learner is down, crash-looping or not discovered."

      - alert: MuZeroNoNewWeights
        # the series must be 15 minutes old (offset), so that a starting learner does not fire
        expr: >-
          muzero_learner_weights_version
          and changes(muzero_learner_weights_version[15m]) == 0
          and muzero_learner_weights_version offset 15m >= 0
        labels:
          severity: warning
        annotations:
          summary: "The learner published no new weights for 15 minutes"
          description: >-
            Weights version {{ $value }} is unchanged: the learner waits for replay (too few
            positions, or the rate limiter), or it is stuck.

      - alert: MuZeroLearnerLossNaN
        # NaN is the one value not equal to itself; the learner also stops on a non-finite loss,
        # which MuZeroServiceDown and MuZeroLearnerMissing then report
        expr: muzero_learner_loss != muzero_learner_loss
        labels:
          severity: critical
        annotations:
          summary: "The learner's {{ $labels.term }} loss is NaN"
          description: "Training diverged: restart from an earlier checkpoint with a lower learning rate."

      - alert: MuZeroActorVersionLagGrowing
        expr: >-
          muzero_actor_weights_version_lag > 20
          and deriv(muzero_actor_weights_version_lag[10m]) > 0
        for: 10m
        labels:
          severity: warning
        annotations:
          summary: "Actor {{ $labels.instance }} falls further behind the learner's weights"
          description: >-
            It plays with weights {{ $value }} versions old and the lag keeps growing: it cannot
            fetch weights as fast as the learner publishes them (network, or an overloaded actor).

      - alert: MuZeroReplayNotGrowing
        expr: >-
          increase(muzero_replay_positions_added_total[10m]) == 0
          and muzero_replay_positions_added_total offset 10m >= 0
        for: 5m
        labels:
          severity: warning
        annotations:
          summary: "Replay received no new positions for 15 minutes"
          description: "No actor delivers games: actors are down, refused (config mismatch) or cannot reach replay."

      - alert: MuZeroRedisDown
        expr: muzero_replay_redis_up == 0
        for: 1m
        labels:
          severity: critical
        annotations:
          summary: "Replay cannot reach Redis"
          description: "Replay answers NOT_SERVING until Redis is back; games are held by the actors meanwhile."

      - alert: MuZeroNoActors
        expr: absent(up{job="actor"} == 1)
        for: 5m
        labels:
          severity: warning
        annotations:
          summary: "No actor has been up for 5 minutes"
          description: "No self-play: nothing new reaches replay."
