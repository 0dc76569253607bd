# Package task: the package termination with a 0.1 s grace period. The episode ends once the package has
# been unsupported (touching neither the table nor a front wheel, away from the bin) for more than 5
# consecutive policy steps, instead of at the first. Evidence: with the termination off, seed 2's model_700
# (sampled actions, 256 episodes) left the package unsupported 695 times; 71% of the first such stretches
# lasted one step, 90% at most 5, and 580 of the 695 ended with the package back on the table or a wheel:
# the termination ended 86% of the episodes on a package hopping under the wheels, not on a throw (a package
# dropped off the table falls for 0.38 s). docs/results/package.md, section 4.
env:
  terminations:
    package_unsupported_grace_s: 0.1
