# A sweep that takes seconds: one maze, two sets, three planners, three seeds (18 runs).
#   mprrt bench examples/bench_quick.yaml --out results/bench_quick
name: quick
seeds: 3
budget: {time_limit: 0.5}
report:
  times: [0.01, 0.1, 0.5]
maps: [maze_small]
primitives: [CAR1, TURTLE2]
planners:
  - rrt
  - sst
  - {planner: sst, label: sst-fine, options: {delta_s: 0.1, delta_bn: 0.2}}
