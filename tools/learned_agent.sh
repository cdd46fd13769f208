#!/usr/bin/env bash
# The learned single-arm agent end to end (issue 14; services/grounding/backends/learned/README.md), the
# commands behind the committed weights and results, in order. Each step can be run alone:
#
#   tools/learned_agent.sh record   [DATA]   100 oracle demonstrations per family, train split, seeds 1..
#   tools/learned_agent.sh train    [DATA]   the 100-demo model's weights (28 min budget on 2 cores)
#   tools/learned_agent.sh guide             those weights with rotation guidance, untrained (the model before)
#   tools/learned_agent.sh guided-run [DATA] the committed model: the guided training run's best epoch
#   tools/learned_agent.sh fewshot  [DATA]   the 1- and 10-demo models of the few-shot curve
#   tools/learned_agent.sh offline           grounding accuracy + GroundSubtask latency on MuJoCo renders
#   tools/learned_agent.sh tables            Table I, the oracle row, Table II and the few-shot curve
#
# DATA defaults to out/learned-data (datasets and training runs are not committed; the weights are).
# Everything runs on this machine's CPUs; nothing is downloaded.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
STEP="${1:?usage: tools/learned_agent.sh record|train|guide|guided-run|fewshot|offline|tables [DATA]}"
DATA="${2:-out/learned-data}"
BIN=build/bin
WEIGHTS=services/grounding/backends/learned/weights
mkdir -p "$DATA"

case "$STEP" in
  record)
    "$BIN/exs2d_record_demos" --family=all --demos=100 --seed_start=1 --out="$DATA/demos-100" --jobs=2
    ;;
  train)
    "$BIN/exs2d_train_grounding" --demos="$DATA/demos-100" --out="$DATA/learned-100" --epochs=40 --max_minutes=28 \
      --seed=1 --threads=2
    cp "$DATA/learned-100/model.pt" "$WEIGHTS/exs2d_learned_unguided.pt"   # then: guide
    cp "$DATA/learned-100/training.json" "$WEIGHTS/training.json"
    cp "$DATA/learned-100/loss_curve.png" "$WEIGHTS/loss_curve.png"
    ;;
  guide)
    # The committed model until 2026-12-24 (the results/bench-learned* runs up to then used it):
    # the 100-demonstration weights of `train` (as committed on 2026-12-23, kept in the model's
    # training record) in a network with rotation guidance, not trained further: the turn prior starts at
    # zero, the mask-overlap weight at its initial 10 (grounding_network.h); its validation figures are
    # guided-run's epoch 0 ("as initialised").
    # The committed model is now guided-run's (README.md, "Committed weights and figures").
    "$BIN/exs2d_train_grounding" --guide_from="$WEIGHTS/exs2d_learned_unguided.pt" --out="$DATA/learned-guided"
    ;;
  guided-run)
    # The committed model (2026-12-24): 5 epochs (the last partial) = 772 iterations in 46.6 min at load 9-15;
    # model.pt is the best validation epoch, epoch 4 (README.md, "Which epoch model.pt holds"), model_last.pt
    # the last. Figures: services/grounding/bench/results/learned/guided_best_run/. The earlier run with
    # --max_minutes=40 kept its last epoch (results/learned/guided_training_run/). With another load the
    # budget ends at another iteration: epochs 1-4 took 43.7 min here.
    "$BIN/exs2d_train_grounding" --demos="$DATA/demos-100" --init_from="$WEIGHTS/exs2d_learned_unguided.pt" \
      --rotation_guidance --rotation_loss_weight=2 --token_dropout=0.1 --seed=1 --threads=2 --epochs=40 \
      --max_minutes=45 --write_last --out="$DATA/learned-guided-train"
    cp "$DATA/learned-guided-train/model.pt" "$WEIGHTS/exs2d_learned.pt"
    cp "$DATA/learned-guided-train/training.json" "$WEIGHTS/training_guided.json"
    cp "$DATA/learned-guided-train/loss_curve.png" "$WEIGHTS/loss_curve_guided.png"
    # Then the 57 recorded decisions of testdata/eval-sample-decisions.json (README.md, Tests) and offline.
    for mode in adaptive fixed none; do
      "$BIN/exs2d_grounding_sim_bench" --backend learned --model "$DATA/learned-guided-train/model.pt" \
        --mask_mode "$mode" --seeds 10 --first_seed 1000 --splits eval --threads 1 --execute teleport \
        --out_dir "$DATA/offline-guided-run" --out_name "sim_accuracy_$mode.json" || true
    done
    ;;
  fewshot)
    # 1 demonstration per family: 12 epochs (36 iterations); 10 per family: 100 iterations (5 epochs). The
    # session's time budget, not a tuned schedule: the few-shot curve mixes demonstrations and training steps.
    for n in 1 10; do
      epochs=1000
      [[ "$n" == 1 ]] && epochs=12
      "$BIN/exs2d_train_grounding" --demos="$DATA/demos-100" --max_episodes_per_family="$n" \
        --out="$DATA/learned-$n" --epochs="$epochs" --max_iterations=100 --seed=1 --threads=2
      cp "$DATA/learned-$n/model.pt" "$WEIGHTS/fewshot/exs2d_learned_${n}demo_unguided.pt"
      # With rotation guidance, as the committed 100-demonstration model (see guide).
      "$BIN/exs2d_train_grounding" --guide_from="$WEIGHTS/fewshot/exs2d_learned_${n}demo_unguided.pt" \
        --out="$DATA/learned-$n-guided"
      cp "$DATA/learned-$n-guided/model.pt" "$WEIGHTS/fewshot/exs2d_learned_${n}demo.pt"
      cp "$DATA/learned-$n/training.json" "$WEIGHTS/fewshot/training_${n}demo.json"
    done
    ;;
  offline)
    for mode in adaptive fixed none; do
      "$BIN/exs2d_grounding_sim_bench" --backend learned --model "$WEIGHTS/exs2d_learned.pt" --mask_mode "$mode" \
        --seeds 10 --first_seed 1000 --splits eval --threads 1 --execute teleport \
        --out_dir services/grounding/bench/results/learned --out_name "sim_accuracy_$mode.json" || true
    done
    ;;
  tables)
    # Table I with the learned agent, 50 eval seeds per family (results/bench-learned/report.md says how many
    # episodes ran if it was stopped); the oracle row; Table II with every ablation (table2 = no_mask,
    # fixed_mask, no_precedence, fixed_allocation), 50 seeds per family (1000 episodes, ~18 min at load 5).
    tools/bench.sh build --grounder=learned --episodes=50 --out=results/bench-learned
    tools/bench.sh build --grounder=oracle --modes=dual_optimal --episodes=50 --out=results/bench-oracle
    tools/bench.sh build --grounder=learned --modes=dual_optimal --ablations=table2 --episodes=50 \
      --oracle_from=results/bench-oracle --out=results/bench-learned-table2
    for n in 1 10; do
      tools/bench.sh build --grounder=learned --grounder_config="$WEIGHTS/fewshot/grounding-${n}demo.yaml" \
        --modes=dual_optimal --episodes=10 --out="results/bench-learned-fewshot-$n"
    done
    "$BIN/exs2d_bench" --fewshot=1:results/bench-learned-fewshot-1,10:results/bench-learned-fewshot-10,100:results/bench-learned \
      --out=results/bench-fewshot
    ;;
  *) echo "unknown step $STEP" >&2; exit 2 ;;
esac
