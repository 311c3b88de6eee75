# BVH → twistmocap segments: CMU data in the Daz-style skeleton (root hip, 43 joints, ZXY
# rotation channels, centimetres), e.g. cmu_10_03_kick_daz.bvh.
# Same as the built-in mapping "daz" (io::builtin_bvh_mapping). Format: docs/bvh.md.
dialect: daz
length_scale_m: 0.01   # centimetres (hip height 0.85 m in frame 0)
axes:
  forward: +Z
  left: +X
  up: +Y
skip_frames: 6       # frame 0 is the rest pose, frames 1-5 blend out of it (~45 rad/s): not motion
root_position: [lThigh, rThigh]
segments:
  pelvis:          {joint: hip}
  torso:           {joint: chest, from: abdomen, to: neck}
  head:            {joint: head, from: neck, to: head}
  left_upper_arm:  {joint: lShldr, to: lForeArm}
  left_forearm:    {joint: lForeArm, to: lHand}
  left_hand:       {joint: lHand, to: lMid2_End}
  right_upper_arm: {joint: rShldr, to: rForeArm}
  right_forearm:   {joint: rForeArm, to: rHand}
  right_hand:      {joint: rHand, to: rMid2_End}
  left_thigh:      {joint: lThigh, to: lShin}
  left_shank:      {joint: lShin, to: lFoot}
  left_foot:       {joint: lFoot, to: lFoot_End}
  right_thigh:     {joint: rThigh, to: rShin}
  right_shank:     {joint: rShin, to: rFoot}
  right_foot:      {joint: rFoot, to: rFoot_End}
