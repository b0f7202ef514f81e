# The paper's LQR baseline: same Q and R, unsaturated command (the plant saturates).
extends: leo
description: LEO orbit correction with the infinite-horizon discrete LQR baseline
controller:
  kind: lqr
