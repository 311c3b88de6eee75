# BVH → twistmocap segments: CMU skeleton, MotionBuilder dialect (root Hips, 31 joints,
# ZYX rotation channels), as in the CMU database's BVH conversions (e.g. cmu_01_01_jumps.bvh).
# Same as the built-in mapping "cmu" (io::builtin_bvh_mapping). Format: docs/bvh.md.
dialect: cmu
length_scale_m: 0.05644444444444444   # CMU units: inches / 0.45 → metres = value × 0.0254 / 0.45
axes:                # the BVH axis along our x (forward), y (left), z (up)
  forward: +Z
  left: +X
  up: +Y
skip_frames: 1       # frame 0 is an added T-pose, not recorded motion
root_position: [LeftUpLeg, RightUpLeg]   # our root = midpoint of the hip joint centres
segments:            # joint: whose global rotation the segment follows; from → to: bone at rest
  pelvis:          {joint: Hips}
  torso:           {joint: Spine1, from: LowerBack, to: Neck}
  head:            {joint: Head, from: Neck, to: Head_End}
  left_upper_arm:  {joint: LeftArm, to: LeftForeArm}
  left_forearm:    {joint: LeftForeArm, to: LeftHand}
  left_hand:       {joint: LeftHand, to: LFingers_End}
  right_upper_arm: {joint: RightArm, to: RightForeArm}
  right_forearm:   {joint: RightForeArm, to: RightHand}
  right_hand:      {joint: RightHand, to: RFingers_End}
  left_thigh:      {joint: LeftUpLeg, to: LeftLeg}
  left_shank:      {joint: LeftLeg, to: LeftFoot}
  left_foot:       {joint: LeftFoot, to: LeftToeBase_End}
  right_thigh:     {joint: RightUpLeg, to: RightLeg}
  right_shank:     {joint: RightLeg, to: RightFoot}
  right_foot:      {joint: RightFoot, to: RightToeBase_End}
