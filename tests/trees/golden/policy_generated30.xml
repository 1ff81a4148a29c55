<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="heater_policy_of_generated">
  <BehaviorTree ID="heater_policy_of_generated">
    <ReactiveFallback name="heater policy of generated">
      <FinalReached name="final state reached?" />
      <Repeat name="next step" num_cycles="-1">
        <Sequence name="perceive and act">
          <Perceive name="perceive state" settle_s="5.0" />
          <Fallback name="dispatch">
            <Sequence name="from base@fixture,heater@table,ring@table,tray@table|human=pick_and_place,robot=idle">
              <StateIs name="state base@fixture,heater@table,ring@table,tray@table|human=pick_and_place,robot=idle?" state="base@fixture,heater@table,ring@table,tray@table|human=pick_and_place,robot=idle" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="PickAndInsert" name="robot:pick_and_insert:heater:base" agent="robot" part="heater" part_source="table" target="base" target_source="fixture" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from base@fixture,heater@table,ring@table,tray@table|human=place_held,robot=idle">
              <StateIs name="state base@fixture,heater@table,ring@table,tray@table|human=place_held,robot=idle?" state="base@fixture,heater@table,ring@table,tray@table|human=place_held,robot=idle" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="PickAndInsert" name="robot:pick_and_insert:heater:base" agent="robot" part="heater" part_source="table" target="base" target_source="fixture" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from base@held:human,heater@fixture,ring@table,tray@table|human=pick_and_hold,robot=pick_and_place">
              <StateIs name="state base@held:human,heater@fixture,ring@table,tray@table|human=pick_and_hold,robot=pick_and_place?" state="base@held:human,heater@fixture,ring@table,tray@table|human=pick_and_hold,robot=pick_and_place" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="PlaceHeld" name="human:place_held:base:fixture" agent="human" part="base" target="fixture" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from base@held:human,heater@held:robot,ring@table,tray@table|human=pick_and_hold,robot=pick_and_hold">
              <StateIs name="state base@held:human,heater@held:robot,ring@table,tray@table|human=pick_and_hold,robot=pick_and_hold?" state="base@held:human,heater@held:robot,ring@table,tray@table|human=pick_and_hold,robot=pick_and_hold" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="PlaceHeld" name="human:place_held:base:fixture" agent="human" part="base" target="fixture" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from base@held:human,heater@table,ring@fixture,tray@table|human=pick_and_hold,robot=pick_and_place">
              <StateIs name="state base@held:human,heater@table,ring@fixture,tray@table|human=pick_and_hold,robot=pick_and_place?" state="base@held:human,heater@table,ring@fixture,tray@table|human=pick_and_hold,robot=pick_and_place" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="PlaceHeld" name="human:place_held:base:fixture" agent="human" part="base" target="fixture" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from base@held:human,heater@table,ring@held:robot,tray@table|human=pick_and_hold,robot=pick_and_hold">
              <StateIs name="state base@held:human,heater@table,ring@held:robot,tray@table|human=pick_and_hold,robot=pick_and_hold?" state="base@held:human,heater@table,ring@held:robot,tray@table|human=pick_and_hold,robot=pick_and_hold" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="PlaceHeld" name="human:place_held:base:fixture" agent="human" part="base" target="fixture" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from base@held:human,heater@table,ring@table,tray@fixture|human=pick_and_hold,robot=pick_and_place">
              <StateIs name="state base@held:human,heater@table,ring@table,tray@fixture|human=pick_and_hold,robot=pick_and_place?" state="base@held:human,heater@table,ring@table,tray@fixture|human=pick_and_hold,robot=pick_and_place" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="PlaceHeld" name="human:place_held:base:fixture" agent="human" part="base" target="fixture" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from base@held:human,heater@table,ring@table,tray@held:robot|human=pick_and_hold,robot=pick_and_hold">
              <StateIs name="state base@held:human,heater@table,ring@table,tray@held:robot|human=pick_and_hold,robot=pick_and_hold?" state="base@held:human,heater@table,ring@table,tray@held:robot|human=pick_and_hold,robot=pick_and_hold" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="PlaceHeld" name="human:place_held:base:fixture" agent="human" part="base" target="fixture" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from base@held:human,heater@table,ring@table,tray@table|human=pick_and_hold,robot=idle">
              <StateIs name="state base@held:human,heater@table,ring@table,tray@table|human=pick_and_hold,robot=idle?" state="base@held:human,heater@table,ring@table,tray@table|human=pick_and_hold,robot=idle" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="PlaceHeld" name="human:place_held:base:fixture" agent="human" part="base" target="fixture" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from base@table,heater@fixture,ring@held:human,tray@table|human=pick_and_hold,robot=pick_and_place">
              <StateIs name="state base@table,heater@fixture,ring@held:human,tray@table|human=pick_and_hold,robot=pick_and_place?" state="base@table,heater@fixture,ring@held:human,tray@table|human=pick_and_hold,robot=pick_and_place" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="PickAndInsert" name="robot:pick_and_insert:heater:base" agent="robot" part="heater" part_source="fixture" target="base" target_source="table" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from base@table,heater@fixture,ring@table,tray@table|human=idle,robot=pick_and_place">
              <StateIs name="state base@table,heater@fixture,ring@table,tray@table|human=idle,robot=pick_and_place?" state="base@table,heater@fixture,ring@table,tray@table|human=idle,robot=pick_and_place" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="PickAndInsert" name="robot:pick_and_insert:heater:base" agent="robot" part="heater" part_source="fixture" target="base" target_source="table" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from base@table,heater@held:robot,ring@held:human,tray@table|human=pick_and_hold,robot=pick_and_hold">
              <StateIs name="state base@table,heater@held:robot,ring@held:human,tray@table|human=pick_and_hold,robot=pick_and_hold?" state="base@table,heater@held:robot,ring@held:human,tray@table|human=pick_and_hold,robot=pick_and_hold" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="InsertHeld" name="robot:insert_held:heater:base" agent="robot" part="heater" target="base" target_source="table" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from base@table,heater@held:robot,ring@table,tray@held:human|human=pick_and_hold,robot=pick_and_hold">
              <StateIs name="state base@table,heater@held:robot,ring@table,tray@held:human|human=pick_and_hold,robot=pick_and_hold?" state="base@table,heater@held:robot,ring@table,tray@held:human|human=pick_and_hold,robot=pick_and_hold" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="InsertHeld" name="robot:insert_held:heater:base" agent="robot" part="heater" target="base" target_source="table" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from base@table,heater@held:robot,ring@table,tray@table|human=idle,robot=pick_and_hold">
              <StateIs name="state base@table,heater@held:robot,ring@table,tray@table|human=idle,robot=pick_and_hold?" state="base@table,heater@held:robot,ring@table,tray@table|human=idle,robot=pick_and_hold" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="InsertHeld" name="robot:insert_held:heater:base" agent="robot" part="heater" target="base" target_source="table" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from base@table,heater@table,ring@fixture,tray@table|human=idle,robot=pick_and_place">
              <StateIs name="state base@table,heater@table,ring@fixture,tray@table|human=idle,robot=pick_and_place?" state="base@table,heater@table,ring@fixture,tray@table|human=idle,robot=pick_and_place" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="PickAndInsert" name="robot:pick_and_insert:heater:base" agent="robot" part="heater" part_source="table" target="base" target_source="table" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from base@table,heater@table,ring@fixture,tray@table|human=pick_and_place,robot=idle">
              <StateIs name="state base@table,heater@table,ring@fixture,tray@table|human=pick_and_place,robot=idle?" state="base@table,heater@table,ring@fixture,tray@table|human=pick_and_place,robot=idle" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="PickAndInsert" name="robot:pick_and_insert:heater:base" agent="robot" part="heater" part_source="table" target="base" target_source="table" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from base@table,heater@table,ring@fixture,tray@table|human=place_held,robot=idle">
              <StateIs name="state base@table,heater@table,ring@fixture,tray@table|human=place_held,robot=idle?" state="base@table,heater@table,ring@fixture,tray@table|human=place_held,robot=idle" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="PickAndInsert" name="robot:pick_and_insert:heater:base" agent="robot" part="heater" part_source="table" target="base" target_source="table" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from base@table,heater@table,ring@held:human,tray@fixture|human=pick_and_hold,robot=pick_and_place">
              <StateIs name="state base@table,heater@table,ring@held:human,tray@fixture|human=pick_and_hold,robot=pick_and_place?" state="base@table,heater@table,ring@held:human,tray@fixture|human=pick_and_hold,robot=pick_and_place" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="PickAndInsert" name="robot:pick_and_insert:heater:base" agent="robot" part="heater" part_source="table" target="base" target_source="table" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from base@table,heater@table,ring@held:human,tray@held:robot|human=pick_and_hold,robot=pick_and_hold">
              <StateIs name="state base@table,heater@table,ring@held:human,tray@held:robot|human=pick_and_hold,robot=pick_and_hold?" state="base@table,heater@table,ring@held:human,tray@held:robot|human=pick_and_hold,robot=pick_and_hold" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="PlaceHeld" name="robot:place_held:tray:fixture" agent="robot" part="tray" target="fixture" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from base@table,heater@table,ring@held:human,tray@table|human=pick_and_hold,robot=idle">
              <StateIs name="state base@table,heater@table,ring@held:human,tray@table|human=pick_and_hold,robot=idle?" state="base@table,heater@table,ring@held:human,tray@table|human=pick_and_hold,robot=idle" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="PickAndInsert" name="robot:pick_and_insert:heater:base" agent="robot" part="heater" part_source="table" target="base" target_source="table" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from base@table,heater@table,ring@held:robot,tray@table|human=idle,robot=pick_and_hold">
              <StateIs name="state base@table,heater@table,ring@held:robot,tray@table|human=idle,robot=pick_and_hold?" state="base@table,heater@table,ring@held:robot,tray@table|human=idle,robot=pick_and_hold" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="HandoverAndPlace" name="robot+human:handover_and_place:ring:fixture" giver="robot" part="ring" taker="human" target="fixture" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from base@table,heater@table,ring@table,tray@fixture|human=idle,robot=pick_and_place">
              <StateIs name="state base@table,heater@table,ring@table,tray@fixture|human=idle,robot=pick_and_place?" state="base@table,heater@table,ring@table,tray@fixture|human=idle,robot=pick_and_place" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="PickAndInsert" name="robot:pick_and_insert:heater:base" agent="robot" part="heater" part_source="table" target="base" target_source="table" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from base@table,heater@table,ring@table,tray@fixture|human=pick_and_place,robot=idle">
              <StateIs name="state base@table,heater@table,ring@table,tray@fixture|human=pick_and_place,robot=idle?" state="base@table,heater@table,ring@table,tray@fixture|human=pick_and_place,robot=idle" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="PickAndInsert" name="robot:pick_and_insert:heater:base" agent="robot" part="heater" part_source="table" target="base" target_source="table" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from base@table,heater@table,ring@table,tray@fixture|human=place_held,robot=idle">
              <StateIs name="state base@table,heater@table,ring@table,tray@fixture|human=place_held,robot=idle?" state="base@table,heater@table,ring@table,tray@fixture|human=place_held,robot=idle" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="PickAndInsert" name="robot:pick_and_insert:heater:base" agent="robot" part="heater" part_source="table" target="base" target_source="table" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from base@table,heater@table,ring@table,tray@held:human|human=pick_and_hold,robot=idle">
              <StateIs name="state base@table,heater@table,ring@table,tray@held:human|human=pick_and_hold,robot=idle?" state="base@table,heater@table,ring@table,tray@held:human|human=pick_and_hold,robot=idle" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="PickAndInsert" name="robot:pick_and_insert:heater:base" agent="robot" part="heater" part_source="table" target="base" target_source="table" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from base@table,heater@table,ring@table,tray@held:robot|human=idle,robot=pick_and_hold">
              <StateIs name="state base@table,heater@table,ring@table,tray@held:robot|human=idle,robot=pick_and_hold?" state="base@table,heater@table,ring@table,tray@held:robot|human=idle,robot=pick_and_hold" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="HandoverAndPlace" name="robot+human:handover_and_place:tray:fixture" giver="robot" part="tray" taker="human" target="fixture" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from base@table,heater@table,ring@table,tray@table|human=idle,robot=idle">
              <StateIs name="state base@table,heater@table,ring@table,tray@table|human=idle,robot=idle?" state="base@table,heater@table,ring@table,tray@table|human=idle,robot=idle" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="PickAndInsert" name="robot:pick_and_insert:heater:base" agent="robot" part="heater" part_source="table" target="base" target_source="table" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from base@table,heater@table,ring@table,tray@table|human=place_held,robot=idle">
              <StateIs name="state base@table,heater@table,ring@table,tray@table|human=place_held,robot=idle?" state="base@table,heater@table,ring@table,tray@table|human=place_held,robot=idle" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="PickAndInsert" name="robot:pick_and_insert:heater:base" agent="robot" part="heater" part_source="table" target="base" target_source="table" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from heater+base@table,ring@held:human,tray@table|human=pick_and_hold,robot=pick_and_insert">
              <StateIs name="state heater+base@table,ring@held:human,tray@table|human=pick_and_hold,robot=pick_and_insert?" state="heater+base@table,ring@held:human,tray@table|human=pick_and_hold,robot=pick_and_insert" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="InsertHeld" name="human:insert_held:ring:heater+base" agent="human" part="ring" target="heater+base" target_source="table" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from heater+base@table,ring@table,tray@table|human=idle,robot=pick_and_insert">
              <StateIs name="state heater+base@table,ring@table,tray@table|human=idle,robot=pick_and_insert?" state="heater+base@table,ring@table,tray@table|human=idle,robot=pick_and_insert" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="PickAndInsert" name="human:pick_and_insert:ring:heater+base" agent="human" part="ring" part_source="table" target="heater+base" target_source="table" />
              </SimTimeLimit>
            </Sequence>
            <Teach name="teach" />
          </Fallback>
        </Sequence>
      </Repeat>
    </ReactiveFallback>
  </BehaviorTree>
  <BehaviorTree ID="HandoverAndPlace">
    <Sequence name="HandoverAndPlace">
      <PrerequisiteGuard name="giver and taker ready for handover and place?" action="handover_and_place" giver="{giver}" taker="{taker}" />
      <MoveTo name="giver move_to at handover" agent="{giver}" at="handover" />
      <Receive name="taker receive part from giver" agent="{taker}" giver="{giver}" part="{part}" />
      <Release name="giver release" agent="{giver}" />
      <MoveTo name="giver move_to at home" agent="{giver}" at="home" />
      <Place name="taker place part at target" agent="{taker}" at="{target}" part="{part}" />
      <RecordAction name="done: giver+taker:handover_and_place:part:target" action="handover_and_place" giver="{giver}" part="{part}" taker="{taker}" target="{target}" />
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="InsertHeld">
    <Sequence name="InsertHeld">
      <PrerequisiteGuard name="agent ready for insert held?" action="insert_held" agent="{agent}" />
      <Insert name="agent insert part onto target" agent="{agent}" onto="{target}" part="{part}" />
      <RecordAction name="done: agent:insert_held:part:target" action="insert_held" agent="{agent}" part="{part}" target="{target}" target_source="{target_source}" />
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="PickAndInsert">
    <Sequence name="PickAndInsert">
      <PrerequisiteGuard name="agent ready for pick and insert?" action="pick_and_insert" agent="{agent}" />
      <Pick name="agent pick part" agent="{agent}" part="{part}" />
      <Insert name="agent insert part onto target" agent="{agent}" onto="{target}" part="{part}" />
      <RecordAction name="done: agent:pick_and_insert:part:target" action="pick_and_insert" agent="{agent}" part="{part}" part_source="{part_source}" target="{target}" target_source="{target_source}" />
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="PlaceHeld">
    <Sequence name="PlaceHeld">
      <PrerequisiteGuard name="agent ready for place held?" action="place_held" agent="{agent}" />
      <Place name="agent place part at target" agent="{agent}" at="{target}" part="{part}" />
      <RecordAction name="done: agent:place_held:part:target" action="place_held" agent="{agent}" part="{part}" target="{target}" />
    </Sequence>
  </BehaviorTree>
  <TreeNodesModel>
    <Condition ID="FinalReached" />
    <SubTree ID="HandoverAndPlace">
      <input_port name="giver" type="std::string" />
      <input_port name="part" type="std::string" />
      <input_port name="taker" type="std::string" />
      <input_port name="target" type="std::string" />
    </SubTree>
    <Action ID="Insert">
      <input_port name="agent" type="std::string" />
      <input_port name="onto" type="std::string" />
      <input_port name="part" type="std::string" />
    </Action>
    <SubTree ID="InsertHeld">
      <input_port name="agent" type="std::string" />
      <input_port name="part" type="std::string" />
      <input_port name="target" type="std::string" />
      <input_port name="target_source" type="std::string" />
    </SubTree>
    <Action ID="MoveTo">
      <input_port name="agent" type="std::string" />
      <input_port name="at" type="std::string" />
    </Action>
    <Action ID="Perceive">
      <input_port name="settle_s" type="std::string" />
    </Action>
    <Action ID="Pick">
      <input_port name="agent" type="std::string" />
      <input_port name="part" type="std::string" />
    </Action>
    <SubTree ID="PickAndInsert">
      <input_port name="agent" type="std::string" />
      <input_port name="part" type="std::string" />
      <input_port name="part_source" type="std::string" />
      <input_port name="target" type="std::string" />
      <input_port name="target_source" type="std::string" />
    </SubTree>
    <Action ID="Place">
      <input_port name="agent" type="std::string" />
      <input_port name="at" type="std::string" />
      <input_port name="part" type="std::string" />
    </Action>
    <SubTree ID="PlaceHeld">
      <input_port name="agent" type="std::string" />
      <input_port name="part" type="std::string" />
      <input_port name="target" type="std::string" />
    </SubTree>
    <Condition ID="PrerequisiteGuard">
      <input_port name="action" type="std::string" />
      <input_port name="agent" type="std::string" />
      <input_port name="giver" type="std::string" />
      <input_port name="taker" type="std::string" />
    </Condition>
    <Action ID="Receive">
      <input_port name="agent" type="std::string" />
      <input_port name="giver" type="std::string" />
      <input_port name="part" type="std::string" />
    </Action>
    <Action ID="RecordAction">
      <input_port name="action" type="std::string" />
      <input_port name="agent" type="std::string" />
      <input_port name="giver" type="std::string" />
      <input_port name="part" type="std::string" />
      <input_port name="part_source" type="std::string" />
      <input_port name="taker" type="std::string" />
      <input_port name="target" type="std::string" />
      <input_port name="target_source" type="std::string" />
    </Action>
    <Action ID="Release">
      <input_port name="agent" type="std::string" />
    </Action>
    <Decorator ID="SimTimeLimit">
      <input_port name="limit_s" type="std::string" />
    </Decorator>
    <Condition ID="StateIs">
      <input_port name="state" type="std::string" />
    </Condition>
    <Action ID="Teach" />
  </TreeNodesModel>
</root>
