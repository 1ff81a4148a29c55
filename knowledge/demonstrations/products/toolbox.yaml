# The 3rdHand toolbox corner: two sides joined in an L, the front standing at the left side's
# end, turned 90 degrees about z (the recording toolbox_coop_4).  Approximate boxes of our own.
kind: product
version: 1
name: toolbox
root: /toolbox/side_left
tolerance: {position_m: 0.015, orientation_deg: 20.0}
parts:
- {name: /toolbox/side_left, type: side_short, box_m: {min: [-0.09, -0.06, -0.005], max: [0.09, 0.06, 0.005]}}
- {name: /toolbox/side_front, type: side_long, box_m: {min: [-0.15, -0.06, -0.005], max: [0.15, 0.06, 0.005]}}
slots:
- {id: corner, parent: /toolbox/side_left, child_type: side_long, position_m: [0.09, 0.0, 0.0],
   quaternion_wxyz: [0.7071067811865476, 0.0, 0.0, 0.7071067811865475]}
