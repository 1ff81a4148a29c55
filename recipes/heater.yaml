# The heater unit by hand: the human seats the base in the fixture, the robot puts the heater
# on it, hands the ring over for the human to insert, and the human closes with the tray.
# Run it: cobot run recipes/heater.yaml --seed 0
kind: recipe
version: 1
name: heater-by-hand
title: Heater unit, hand-authored (basic and collaborative skills)
model: heater
steps:
  - pick_and_place: {agent: human, part: base, target: fixture}
  - pick_and_insert: {agent: robot, part: heater, target: base}
  - pick_and_hold: {agent: robot, part: ring}
  - handover_and_insert: {giver: robot, taker: human, part: ring, target: heater+base}
  - pick_and_insert: {agent: human, part: tray, target: heater+base+ring}
