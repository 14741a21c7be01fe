# `promtool test rules deploy/prometheus/alerts_test.yml`: each alert fires on the series it is
# meant for, and stays quiet on a healthy run.
rule_files:
  - alerts.yml

evaluation_interval: 1m

tests:
  - name: a healthy run fires nothing
    interval: 1m
    input_series:
      - series: 'up{job="learner", instance="l:9102"}'
        values: '1x40'
      - series: 'up{job="actor", instance="a1:9104"}'
        values: '1x40'
      - series: 'muzero_learner_weights_version{job="learner", instance="l:9102"}'
        values: '0+10x40'
      - series: 'muzero_learner_loss{job="learner", instance="l:9102", term="total"}'
        values: '3-0.01x40'
      - series: 'muzero_actor_weights_version_lag{job="actor", instance="a1:9104"}'
        values: '0 3 1 5 2 0 4 1 3 0 2 5 1 0 3 2 4 1 0 2 3 1 0 5 2 1 3 0 4 2 1 0 3 2 5 1 0 2 4 1 0'
      - series: 'muzero_replay_positions_added_total{job="replay", instance="r:9101"}'
        values: '0+500x40'
      - series: 'muzero_replay_redis_up{job="replay", instance="r:9101"}'
        values: '1x40'
    alert_rule_test:
      - {eval_time: 40m, alertname: MuZeroServiceDown}
      - {eval_time: 40m, alertname: MuZeroLearnerMissing}
      - {eval_time: 40m, alertname: MuZeroNoNewWeights}
      - {eval_time: 40m, alertname: MuZeroLearnerLossNaN}
      - {eval_time: 40m, alertname: MuZeroActorVersionLagGrowing}
      - {eval_time: 40m, alertname: MuZeroReplayNotGrowing}
      - {eval_time: 40m, alertname: MuZeroRedisDown}
      - {eval_time: 40m, alertname: MuZeroNoActors}

  - name: a learner that stops publishing, a NaN loss, a lagging actor, a stalled replay
    interval: 1m
    input_series:
      - series: 'up{job="learner", instance="l:9102"}'
        values: '1x40'
      - series: 'up{job="actor", instance="a1:9104"}'
        values: '1x40'
      - series: 'up{job="actor", instance="a2:9104"}'
        values: '1x10 0x30'
      # new weights for 10 minutes, then none
      - series: 'muzero_learner_weights_version{job="learner", instance="l:9102"}'
        values: '0+10x10 100x30'
      - series: 'muzero_learner_loss{job="learner", instance="l:9102", term="total"}'
        values: '3x30 NaN NaN NaN NaN NaN NaN NaN NaN NaN NaN'
      - series: 'muzero_learner_loss{job="learner", instance="l:9102", term="reward"}'
        values: '1x40'
      - series: 'muzero_actor_weights_version_lag{job="actor", instance="a1:9104"}'
        values: '0x10 0+5x30'
      - series: 'muzero_replay_positions_added_total{job="replay", instance="r:9101"}'
        values: '0+500x10 5000x30'
      - series: 'muzero_replay_redis_up{job="replay", instance="r:9101"}'
        values: '1x30 0x10'
    alert_rule_test:
      - eval_time: 40m
        alertname: MuZeroNoNewWeights
        exp_alerts:
          - exp_labels: {severity: warning, job: learner, instance: "l:9102"}
            exp_annotations:
              summary: "The learner published no new weights for 15 minutes"
              description: >-
                Weights version 100 is unchanged: the learner waits for replay (too few
                positions, or the rate limiter), or it is stuck.
      - eval_time: 40m
        alertname: MuZeroLearnerLossNaN
        exp_alerts:
          - exp_labels: {severity: critical, job: learner, instance: "l:9102", term: total}
            exp_annotations:
              summary: "The learner's total loss is NaN"
              description: "Training diverged: restart from an earlier checkpoint with a lower learning rate."
      - eval_time: 40m
        alertname: MuZeroActorVersionLagGrowing
        exp_alerts:
          - exp_labels: {severity: warning, job: actor, instance: "a1:9104"}
            exp_annotations:
              summary: "Actor a1:9104 falls further behind the learner's weights"
              description: >-
                It plays with weights 145 versions old and the lag keeps growing: it cannot
                fetch weights as fast as the learner publishes them (network, or an overloaded actor).
      - eval_time: 40m
        alertname: MuZeroReplayNotGrowing
        exp_alerts:
          - exp_labels: {severity: warning, job: replay, instance: "r:9101"}
            exp_annotations:
              summary: "Replay received no new positions for 15 minutes"
              description: "No actor delivers games: actors are down, refused (config mismatch) or cannot reach replay."
      - eval_time: 40m
        alertname: MuZeroRedisDown
        exp_alerts:
          - exp_labels: {severity: critical, job: replay, instance: "r:9101"}
            exp_annotations:
              summary: "Replay cannot reach Redis"
              description: "Replay answers NOT_SERVING until Redis is back; games are held by the actors meanwhile."
      - eval_time: 40m
        alertname: MuZeroServiceDown
        exp_alerts:
          - exp_labels: {severity: warning, job: actor, instance: "a2:9104"}
            exp_annotations:
              summary: "actor at a2:9104 does not answer /metrics"
              description: "Prometheus has failed to scrape a2:9104 for 2 minutes."
      - {eval_time: 40m, alertname: MuZeroLearnerMissing}
      - {eval_time: 40m, alertname: MuZeroNoActors}

  - name: nothing up at all
    interval: 1m
    input_series:
      - series: 'up{job="replay", instance="r:9101"}'
        values: '1x10'
    alert_rule_test:
      - eval_time: 10m
        alertname: MuZeroLearnerMissing
        exp_alerts:
          - exp_labels: {severity: critical}
            exp_annotations:
              summary: "No learner has been up for 5 minutes"
              description: "Nothing trains: the learner is down, crash-looping or not discovered."
      - eval_time: 10m
        alertname: MuZeroNoActors
        exp_alerts:
          - exp_labels: {severity: warning}
            exp_annotations:
              summary: "No actor has been up for 5 minutes"
              description: "No self-play: nothing new reaches replay."
