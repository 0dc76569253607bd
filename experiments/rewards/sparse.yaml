# Extrinsic reward only: the sparse task reward with the standing and shaping terms, no RND (paper Fig. 4).
rnd:
  enabled: false
