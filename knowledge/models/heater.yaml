# The worked example of Akkaladevi et al. (2018): a heater unit assembled by a human and a UR10.
# Reference: docs/model.md (every field), docs/heater.md (how the proposal counts arise).
kind: model
version: 1
name: heater
title: Heater unit (base, heater, ring, tray)
description: >
  A base plate, a heating element that goes onto it, a clamping ring onto the heater and a
  cover tray on top. The human may not touch the heating element (nor anything it is part
  of); the robot's gripper cannot take the wide base plate.

agents:
  human: {type: human}
  robot: {type: robot}

locations:
  table:    {kind: surface, position: [0.60, -0.40, 0.0], doc: "storage area where the parts arrive"}
  fixture:  {kind: surface, position: [0.72, 0.15, 0.0], doc: "assembly fixture"}
  handover: {kind: pose, position: [0.70, 0.40, 0.30], doc: "where the robot presents a part to the human"}
  home:     {kind: pose, doc: "the robot's rest pose"}

parts:
  base:   {size: [0.24, 0.24, 0.03], mass: 0.8, color: [0.55, 0.55, 0.60, 1.0]}
  heater: {size: [0.07, 0.14, 0.05], mass: 0.5, color: [0.80, 0.30, 0.20, 1.0]}
  ring:   {size: [0.06, 0.18, 0.03], mass: 0.2, color: [0.85, 0.75, 0.20, 1.0]}
  tray:   {size: [0.08, 0.22, 0.02], mass: 0.3, color: [0.25, 0.45, 0.80, 1.0]}

# Which part goes onto which to make each compound; offset = position [m] of the inserted
# object's frame in the frame of the object it goes onto (frames at the bottom centre).
compounds:
  heater+base:           {insert: heater, onto: base, offset: [0.0, 0.0, 0.03]}
  heater+base+ring:      {insert: ring, onto: heater+base, offset: [0.0, 0.0, 0.08]}
  heater+base+ring+tray: {insert: tray, onto: heater+base+ring, offset: [0.0, 0.0, 0.11]}

# Which atomic action classes each agent type can perform at all.
capabilities:
  human: [pick, place, insert, hold, receive, release, idle]
  robot: [pick, place, insert, hold, release, move_to, idle]

# Which atomic action classes each object type supports, for which agent type.
affordances:
  base:   {human: [pick, place, insert, hold, receive]}
  heater: {robot: [pick, place, insert, hold]}
  ring:   {human: [pick, place, insert, hold, receive], robot: [pick, place, insert, hold]}
  tray:   {human: [pick, place, insert, hold, receive], robot: [pick, place, insert, hold]}
  # The robot grasps a heater+base by the heater, but only the human can seat the wide base
  # in the fixture; once the ring is on, the robot can set the unit down.
  heater+base:      {robot: [pick, hold]}
  heater+base+ring: {robot: [hold, place]}

# Named sets of action classes, usable in prerequisites.
action_groups:
  # After these, an agent's hand is free (or its part of the work is done).
  done: [idle, pick_and_place, pick_and_insert, place_held, insert_held,
         mount, pick_and_mount, handover_and_insert, handover_and_place]
  # After these, an agent may be holding a part.
  holding: [pick_and_hold, mount, pick_and_mount]

actions:
  # --- atomic: one motion of one agent, on at most one part -------------------------------
  pick:    {level: atomic, acts_on: part, doc: "take a part from a surface"}
  place:   {level: atomic, acts_on: part, target: location, doc: "put the held part on a surface"}
  insert:  {level: atomic, acts_on: part, target: part, doc: "put the held part onto another part, making a compound"}
  hold:    {level: atomic, acts_on: part, doc: "keep holding the part"}
  receive: {level: atomic, acts_on: part, doc: "take a part from another agent's hand"}
  release: {level: atomic, step_only: true, doc: "let go of a part that another agent also holds"}
  move_to: {level: atomic, target: pose, step_only: true, doc: "move to a pose"}
  idle:    {level: atomic, doc: "do nothing"}

  # --- basic: several motions of one agent ----------------------------------------------
  pick_and_place:
    level: basic
    target: location
    after: [done]
    steps:
      - {do: pick, part: part}
      - {do: place, part: part, at: target}
  pick_and_insert:
    level: basic
    target: object
    after: [done]
    steps:
      - {do: pick, part: part}
      - {do: insert, part: part, onto: target}
  pick_and_hold:
    level: basic
    after: [done]
    steps:
      - {do: pick, part: part}
      - {do: hold, part: part}
  place_held:
    level: basic
    part: {held_by: self}
    target: location
    after: [holding]
    steps:
      - {do: place, part: part, at: target}
  insert_held:
    level: basic
    part: {held_by: self}
    target: object
    after: [holding]
    steps:
      - {do: insert, part: part, onto: target}

  # --- collaborative: both agents ------------------------------------------------------
  mount:
    level: collaborative
    doc: both hold a part; the robot puts its part onto the human's, the human lets go
    roles: {robot: robot, human: human}
    part: {held_by: robot}
    target: {held_by: human}
    after: {robot: [pick_and_hold], human: [pick_and_hold]}
    steps:
      - {by: robot, do: insert, part: part, onto: target}
      - {by: human, do: release}
  pick_and_mount:
    level: collaborative
    doc: the robot holds a part; the human picks another and puts it onto the robot's part
    roles: {robot: robot, human: human}
    target: {held_by: robot}
    after: {robot: [holding], human: [done]}
    steps:
      - {by: robot, do: hold, part: target}
      - {by: human, do: pick, part: part}
      - {by: human, do: insert, part: part, onto: target}
      - {by: human, do: release}
  handover_and_insert:
    level: collaborative
    doc: the robot hands its part to the human, who puts it onto a part on a surface
    roles: {giver: robot, taker: human}
    part: {held_by: giver}
    target: object
    after: {giver: [pick_and_hold], taker: [done]}
    steps:
      - {by: giver, do: move_to, at: handover}
      - {by: taker, do: receive, part: part, from: giver}
      - {by: giver, do: release}
      - {by: giver, do: move_to, at: home}
      - {by: taker, do: insert, part: part, onto: target}
  handover_and_place:
    level: collaborative
    doc: the robot hands its part to the human, who puts it on a surface
    roles: {giver: robot, taker: human}
    part: {held_by: giver}
    target: location
    after: {giver: [pick_and_hold], taker: [done]}
    steps:
      - {by: giver, do: move_to, at: handover}
      - {by: taker, do: receive, part: part, from: giver}
      - {by: giver, do: release}
      - {by: giver, do: move_to, at: home}
      - {by: taker, do: place, part: part, at: target}

initial:
  objects: {table: [base, heater, ring, tray]}
  # Every agent's previous action; agents not listed start after `idle`.
  last: {}

final:
  # The finished unit lies on a surface (any), and nobody holds anything.
  objects: {any: [heater+base+ring+tray]}
