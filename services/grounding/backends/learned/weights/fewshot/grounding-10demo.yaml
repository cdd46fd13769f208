# The grounding service with the few-shot learned agent trained on 10 demonstration(s) per family
# (README.md beside this file); every other key keeps its default. Used by the few-shot benchmark:
#   tools/bench.sh build --grounder=learned --grounder_config=services/grounding/backends/learned/weights/fewshot/grounding-10demo.yaml ...
backend: learned
learned:
  model_path: services/grounding/backends/learned/weights/fewshot/exs2d_learned_10demo.pt
