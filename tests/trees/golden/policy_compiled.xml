<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="heater_policy_of_demo">
  <BehaviorTree ID="heater_policy_of_demo">
    <ReactiveFallback name="heater policy of demo">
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
            <Sequence name="from base@held:human,heater@held:robot,ring@table,tray@table|human=pick_and_hold,robot=pick_and_hold">
              <StateIs name="state base@held:human,heater@held:robot,ring@table,tray@table|human=pick_and_hold,robot=pick_and_hold?" state="base@held:human,heater@held:robot,ring@table,tray@table|human=pick_and_hold,robot=pick_and_hold" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="Mount" name="robot+human:mount:heater:base" human="human" part="heater" robot="robot" target="base" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from base@held:human,heater@table,ring@table,tray@table|human=pick_and_hold,robot=idle">
              <StateIs name="state base@held:human,heater@table,ring@table,tray@table|human=pick_and_hold,robot=idle?" state="base@held:human,heater@table,ring@table,tray@table|human=pick_and_hold,robot=idle" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="PickAndHold" name="robot:pick_and_hold:heater" agent="robot" part="heater" part_source="table" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from base@table,heater@table,ring@table,tray@table|human=idle,robot=idle">
              <StateIs name="state base@table,heater@table,ring@table,tray@table|human=idle,robot=idle?" state="base@table,heater@table,ring@table,tray@table|human=idle,robot=idle" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="PickAndPlace" name="human:pick_and_place:base:fixture" agent="human" part="base" part_source="table" target="fixture" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from heater+base+ring@fixture,tray@table|human=handover_and_insert,robot=handover_and_insert">
              <StateIs name="state heater+base+ring@fixture,tray@table|human=handover_and_insert,robot=handover_and_insert?" state="heater+base+ring@fixture,tray@table|human=handover_and_insert,robot=handover_and_insert" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="PickAndInsert" name="human:pick_and_insert:tray:heater+base+ring" agent="human" part="tray" part_source="table" target="heater+base+ring" target_source="fixture" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from heater+base+ring@fixture,tray@table|human=pick_and_mount,robot=place_held">
              <StateIs name="state heater+base+ring@fixture,tray@table|human=pick_and_mount,robot=place_held?" state="heater+base+ring@fixture,tray@table|human=pick_and_mount,robot=place_held" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="PickAndInsert" name="human:pick_and_insert:tray:heater+base+ring" agent="human" part="tray" part_source="table" target="heater+base+ring" target_source="fixture" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from heater+base+ring@held:robot,tray@table|human=pick_and_mount,robot=pick_and_mount">
              <StateIs name="state heater+base+ring@held:robot,tray@table|human=pick_and_mount,robot=pick_and_mount?" state="heater+base+ring@held:robot,tray@table|human=pick_and_mount,robot=pick_and_mount" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="PlaceHeld" name="robot:place_held:heater+base+ring:fixture" agent="robot" part="heater+base+ring" target="fixture" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from heater+base@fixture,ring@held:robot,tray@table|human=pick_and_place,robot=pick_and_hold">
              <StateIs name="state heater+base@fixture,ring@held:robot,tray@table|human=pick_and_place,robot=pick_and_hold?" state="heater+base@fixture,ring@held:robot,tray@table|human=pick_and_place,robot=pick_and_hold" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="HandoverAndInsert" name="robot+human:handover_and_insert:ring:heater+base" giver="robot" part="ring" taker="human" target="heater+base" target_source="fixture" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from heater+base@fixture,ring@table,tray@table|human=pick_and_place,robot=pick_and_insert">
              <StateIs name="state heater+base@fixture,ring@table,tray@table|human=pick_and_place,robot=pick_and_insert?" state="heater+base@fixture,ring@table,tray@table|human=pick_and_place,robot=pick_and_insert" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="PickAndHold" name="robot:pick_and_hold:ring" agent="robot" part="ring" part_source="table" />
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from heater+base@held:robot,ring@table,tray@table|human=mount,robot=mount">
              <StateIs name="state heater+base@held:robot,ring@table,tray@table|human=mount,robot=mount?" state="heater+base@held:robot,ring@table,tray@table|human=mount,robot=mount" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <SubTree ID="PickAndMount" name="robot+human:pick_and_mount:ring:heater+base" human="human" part="ring" part_source="table" robot="robot" target="heater+base" />
              </SimTimeLimit>
            </Sequence>
            <Teach name="teach" />
          </Fallback>
        </Sequence>
      </Repeat>
    </ReactiveFallback>
  </BehaviorTree>
  <BehaviorTree ID="HandoverAndInsert">
    <Sequence name="HandoverAndInsert">
      <PrerequisiteGuard name="giver and taker ready for handover and insert?" action="handover_and_insert" giver="{giver}" taker="{taker}" />
      <MoveTo name="giver move_to at handover" agent="{giver}" at="handover" />
      <Receive name="taker receive part from giver" agent="{taker}" giver="{giver}" part="{part}" />
      <Release name="giver release" agent="{giver}" />
      <MoveTo name="giver move_to at home" agent="{giver}" at="home" />
      <Insert name="taker insert part onto target" agent="{taker}" onto="{target}" part="{part}" />
      <RecordAction name="done: giver+taker:handover_and_insert:part:target" action="handover_and_insert" giver="{giver}" part="{part}" taker="{taker}" target="{target}" target_source="{target_source}" />
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Mount">
    <Sequence name="Mount">
      <PrerequisiteGuard name="robot and human ready for mount?" action="mount" human="{human}" robot="{robot}" />
      <Insert name="robot insert part onto target" agent="{robot}" onto="{target}" part="{part}" />
      <Release name="human release" agent="{human}" />
      <RecordAction name="done: robot+human:mount:part:target" action="mount" human="{human}" part="{part}" robot="{robot}" target="{target}" />
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="PickAndHold">
    <Sequence name="PickAndHold">
      <PrerequisiteGuard name="agent ready for pick and hold?" action="pick_and_hold" agent="{agent}" />
      <Pick name="agent pick part" agent="{agent}" part="{part}" />
      <Hold name="agent hold part" agent="{agent}" part="{part}" />
      <RecordAction name="done: agent:pick_and_hold:part" action="pick_and_hold" agent="{agent}" part="{part}" part_source="{part_source}" />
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
  <BehaviorTree ID="PickAndMount">
    <Sequence name="PickAndMount">
      <PrerequisiteGuard name="robot and human ready for pick and mount?" action="pick_and_mount" human="{human}" robot="{robot}" />
      <Hold name="robot hold target" agent="{robot}" part="{target}" />
      <Pick name="human pick part" agent="{human}" part="{part}" />
      <Insert name="human insert part onto target" agent="{human}" onto="{target}" part="{part}" />
      <Release name="human release" agent="{human}" />
      <RecordAction name="done: robot+human:pick_and_mount:part:target" action="pick_and_mount" human="{human}" part="{part}" part_source="{part_source}" robot="{robot}" target="{target}" />
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="PickAndPlace">
    <Sequence name="PickAndPlace">
      <PrerequisiteGuard name="agent ready for pick and place?" action="pick_and_place" agent="{agent}" />
      <Pick name="agent pick part" agent="{agent}" part="{part}" />
      <Place name="agent place part at target" agent="{agent}" at="{target}" part="{part}" />
      <RecordAction name="done: agent:pick_and_place:part:target" action="pick_and_place" agent="{agent}" part="{part}" part_source="{part_source}" target="{target}" />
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
    <SubTree ID="HandoverAndInsert">
      <input_port name="giver" type="std::string" />
      <input_port name="part" type="std::string" />
      <input_port name="taker" type="std::string" />
      <input_port name="target" type="std::string" />
      <input_port name="target_source" type="std::string" />
    </SubTree>
    <Action ID="Hold">
      <input_port name="agent" type="std::string" />
      <input_port name="part" type="std::string" />
    </Action>
    <Action ID="Insert">
      <input_port name="agent" type="std::string" />
      <input_port name="onto" type="std::string" />
      <input_port name="part" type="std::string" />
    </Action>
    <SubTree ID="Mount">
      <input_port name="human" type="std::string" />
      <input_port name="part" type="std::string" />
      <input_port name="robot" type="std::string" />
      <input_port name="target" type="std::string" />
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
    <SubTree ID="PickAndHold">
      <input_port name="agent" type="std::string" />
      <input_port name="part" type="std::string" />
      <input_port name="part_source" type="std::string" />
    </SubTree>
    <SubTree ID="PickAndInsert">
      <input_port name="agent" type="std::string" />
      <input_port name="part" type="std::string" />
      <input_port name="part_source" type="std::string" />
      <input_port name="target" type="std::string" />
      <input_port name="target_source" type="std::string" />
    </SubTree>
    <SubTree ID="PickAndMount">
      <input_port name="human" type="std::string" />
      <input_port name="part" type="std::string" />
      <input_port name="part_source" type="std::string" />
      <input_port name="robot" type="std::string" />
      <input_port name="target" type="std::string" />
    </SubTree>
    <SubTree ID="PickAndPlace">
      <input_port name="agent" type="std::string" />
      <input_port name="part" type="std::string" />
      <input_port name="part_source" type="std::string" />
      <input_port name="target" type="std::string" />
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
      <input_port name="human" type="std::string" />
      <input_port name="robot" type="std::string" />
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
      <input_port name="human" type="std::string" />
      <input_port name="part" type="std::string" />
      <input_port name="part_source" type="std::string" />
      <input_port name="robot" type="std::string" />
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
