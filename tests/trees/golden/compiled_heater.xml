<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="heater_policy_of_anna">
  <BehaviorTree ID="heater_policy_of_anna">
    <ReactiveFallback name="heater policy of anna">
      <FinalReached name="final state reached?" />
      <Repeat name="next step" num_cycles="-1">
        <Sequence name="perceive and act">
          <Perceive name="perceive state" settle_s="5.0" />
          <Fallback name="dispatch">
            <Sequence name="from base@fixture,heater@table,ring@table,tray@table|human=pick_and_place,robot=idle">
              <StateIs name="state base@fixture,heater@table,ring@table,tray@table|human=pick_and_place,robot=idle?" state="base@fixture,heater@table,ring@table,tray@table|human=pick_and_place,robot=idle" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <Sequence name="robot:pick_and_insert:heater:base">
                  <PrerequisiteGuard name="robot ready for pick and insert?" />
                  <robot_pick_heater name="robot pick heater" agent="robot" do="pick" part="heater" />
                  <robot_insert_heater_onto_base name="robot insert heater onto base" agent="robot" do="insert" onto="base" part="heater" />
                  <RecordAction name="done: robot:pick_and_insert:heater:base" />
                </Sequence>
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from base@held:human,heater@held:robot,ring@table,tray@table|human=pick_and_hold,robot=pick_and_hold">
              <StateIs name="state base@held:human,heater@held:robot,ring@table,tray@table|human=pick_and_hold,robot=pick_and_hold?" state="base@held:human,heater@held:robot,ring@table,tray@table|human=pick_and_hold,robot=pick_and_hold" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <Sequence name="robot+human:mount:heater:base">
                  <PrerequisiteGuard name="robot and human ready for mount?" />
                  <robot_insert_heater_onto_base name="robot insert heater onto base" agent="robot" do="insert" onto="base" part="heater" />
                  <human_release name="human release" agent="human" do="release" />
                  <RecordAction name="done: robot+human:mount:heater:base" />
                </Sequence>
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from base@held:human,heater@table,ring@table,tray@table|human=pick_and_hold,robot=idle">
              <StateIs name="state base@held:human,heater@table,ring@table,tray@table|human=pick_and_hold,robot=idle?" state="base@held:human,heater@table,ring@table,tray@table|human=pick_and_hold,robot=idle" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <Sequence name="robot:pick_and_hold:heater">
                  <PrerequisiteGuard name="robot ready for pick and hold?" />
                  <robot_pick_heater name="robot pick heater" agent="robot" do="pick" part="heater" />
                  <robot_hold_heater name="robot hold heater" agent="robot" do="hold" part="heater" />
                  <RecordAction name="done: robot:pick_and_hold:heater" />
                </Sequence>
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from base@table,heater@table,ring@table,tray@table|human=idle,robot=idle">
              <StateIs name="state base@table,heater@table,ring@table,tray@table|human=idle,robot=idle?" state="base@table,heater@table,ring@table,tray@table|human=idle,robot=idle" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <Sequence name="human:pick_and_place:base:fixture">
                  <PrerequisiteGuard name="human ready for pick and place?" />
                  <human_pick_base name="human pick base" agent="human" do="pick" part="base" />
                  <human_place_base_at_fixture name="human place base at fixture" agent="human" at="fixture" do="place" part="base" />
                  <RecordAction name="done: human:pick_and_place:base:fixture" />
                </Sequence>
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from heater+base+ring@fixture,tray@table|human=handover_and_insert,robot=handover_and_insert">
              <StateIs name="state heater+base+ring@fixture,tray@table|human=handover_and_insert,robot=handover_and_insert?" state="heater+base+ring@fixture,tray@table|human=handover_and_insert,robot=handover_and_insert" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <Sequence name="human:pick_and_insert:tray:heater+base+ring">
                  <PrerequisiteGuard name="human ready for pick and insert?" />
                  <human_pick_tray name="human pick tray" agent="human" do="pick" part="tray" />
                  <human_insert_tray_onto_heater_base_ring name="human insert tray onto heater+base+ring" agent="human" do="insert" onto="heater+base+ring" part="tray" />
                  <RecordAction name="done: human:pick_and_insert:tray:heater+base+ring" />
                </Sequence>
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from heater+base+ring@fixture,tray@table|human=pick_and_mount,robot=place_held">
              <StateIs name="state heater+base+ring@fixture,tray@table|human=pick_and_mount,robot=place_held?" state="heater+base+ring@fixture,tray@table|human=pick_and_mount,robot=place_held" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <Sequence name="human:pick_and_insert:tray:heater+base+ring">
                  <PrerequisiteGuard name="human ready for pick and insert?" />
                  <human_pick_tray name="human pick tray" agent="human" do="pick" part="tray" />
                  <human_insert_tray_onto_heater_base_ring name="human insert tray onto heater+base+ring" agent="human" do="insert" onto="heater+base+ring" part="tray" />
                  <RecordAction name="done: human:pick_and_insert:tray:heater+base+ring" />
                </Sequence>
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from heater+base+ring@held:robot,tray@table|human=pick_and_mount,robot=pick_and_mount">
              <StateIs name="state heater+base+ring@held:robot,tray@table|human=pick_and_mount,robot=pick_and_mount?" state="heater+base+ring@held:robot,tray@table|human=pick_and_mount,robot=pick_and_mount" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <Sequence name="robot:place_held:heater+base+ring:fixture">
                  <PrerequisiteGuard name="robot ready for place held?" />
                  <robot_place_heater_base_ring_at_fixture name="robot place heater+base+ring at fixture" agent="robot" at="fixture" do="place" part="heater+base+ring" />
                  <RecordAction name="done: robot:place_held:heater+base+ring:fixture" />
                </Sequence>
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from heater+base@fixture,ring@held:robot,tray@table|human=pick_and_place,robot=pick_and_hold">
              <StateIs name="state heater+base@fixture,ring@held:robot,tray@table|human=pick_and_place,robot=pick_and_hold?" state="heater+base@fixture,ring@held:robot,tray@table|human=pick_and_place,robot=pick_and_hold" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <Sequence name="robot+human:handover_and_insert:ring:heater+base">
                  <PrerequisiteGuard name="robot and human ready for handover and insert?" />
                  <robot_move_to_at_handover name="robot move_to at handover" agent="robot" at="handover" do="move_to" />
                  <human_receive_ring_from_robot name="human receive ring from robot" agent="human" do="receive" giver="robot" part="ring" />
                  <robot_release name="robot release" agent="robot" do="release" />
                  <robot_move_to_at_home name="robot move_to at home" agent="robot" at="home" do="move_to" />
                  <human_insert_ring_onto_heater_base name="human insert ring onto heater+base" agent="human" do="insert" onto="heater+base" part="ring" />
                  <RecordAction name="done: robot+human:handover_and_insert:ring:heater+base" />
                </Sequence>
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from heater+base@fixture,ring@table,tray@table|human=pick_and_place,robot=pick_and_insert">
              <StateIs name="state heater+base@fixture,ring@table,tray@table|human=pick_and_place,robot=pick_and_insert?" state="heater+base@fixture,ring@table,tray@table|human=pick_and_place,robot=pick_and_insert" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <Sequence name="robot:pick_and_hold:ring">
                  <PrerequisiteGuard name="robot ready for pick and hold?" />
                  <robot_pick_ring name="robot pick ring" agent="robot" do="pick" part="ring" />
                  <robot_hold_ring name="robot hold ring" agent="robot" do="hold" part="ring" />
                  <RecordAction name="done: robot:pick_and_hold:ring" />
                </Sequence>
              </SimTimeLimit>
            </Sequence>
            <Sequence name="from heater+base@held:robot,ring@table,tray@table|human=mount,robot=mount">
              <StateIs name="state heater+base@held:robot,ring@table,tray@table|human=mount,robot=mount?" state="heater+base@held:robot,ring@table,tray@table|human=mount,robot=mount" />
              <SimTimeLimit name="within 60 s" limit_s="60.0">
                <Sequence name="robot+human:pick_and_mount:ring:heater+base">
                  <PrerequisiteGuard name="robot and human ready for pick and mount?" />
                  <robot_hold_heater_base name="robot hold heater+base" agent="robot" do="hold" part="heater+base" />
                  <human_pick_ring name="human pick ring" agent="human" do="pick" part="ring" />
                  <human_insert_ring_onto_heater_base name="human insert ring onto heater+base" agent="human" do="insert" onto="heater+base" part="ring" />
                  <human_release name="human release" agent="human" do="release" />
                  <RecordAction name="done: robot+human:pick_and_mount:ring:heater+base" />
                </Sequence>
              </SimTimeLimit>
            </Sequence>
            <Teach name="teach" />
          </Fallback>
        </Sequence>
      </Repeat>
    </ReactiveFallback>
  </BehaviorTree>
  <TreeNodesModel>
    <Condition ID="FinalReached" />
    <Action ID="Perceive">
      <input_port name="settle_s" type="std::string" />
    </Action>
    <Condition ID="PrerequisiteGuard" />
    <Action ID="RecordAction" />
    <Decorator ID="SimTimeLimit">
      <input_port name="limit_s" type="std::string" />
    </Decorator>
    <Condition ID="StateIs">
      <input_port name="state" type="std::string" />
    </Condition>
    <Action ID="Teach" />
    <Action ID="human_insert_ring_onto_heater_base">
      <input_port name="agent" type="std::string" />
      <input_port name="do" type="std::string" />
      <input_port name="onto" type="std::string" />
      <input_port name="part" type="std::string" />
    </Action>
    <Action ID="human_insert_tray_onto_heater_base_ring">
      <input_port name="agent" type="std::string" />
      <input_port name="do" type="std::string" />
      <input_port name="onto" type="std::string" />
      <input_port name="part" type="std::string" />
    </Action>
    <Action ID="human_pick_base">
      <input_port name="agent" type="std::string" />
      <input_port name="do" type="std::string" />
      <input_port name="part" type="std::string" />
    </Action>
    <Action ID="human_pick_ring">
      <input_port name="agent" type="std::string" />
      <input_port name="do" type="std::string" />
      <input_port name="part" type="std::string" />
    </Action>
    <Action ID="human_pick_tray">
      <input_port name="agent" type="std::string" />
      <input_port name="do" type="std::string" />
      <input_port name="part" type="std::string" />
    </Action>
    <Action ID="human_place_base_at_fixture">
      <input_port name="agent" type="std::string" />
      <input_port name="at" type="std::string" />
      <input_port name="do" type="std::string" />
      <input_port name="part" type="std::string" />
    </Action>
    <Action ID="human_receive_ring_from_robot">
      <input_port name="agent" type="std::string" />
      <input_port name="do" type="std::string" />
      <input_port name="giver" type="std::string" />
      <input_port name="part" type="std::string" />
    </Action>
    <Action ID="human_release">
      <input_port name="agent" type="std::string" />
      <input_port name="do" type="std::string" />
    </Action>
    <Action ID="robot_hold_heater">
      <input_port name="agent" type="std::string" />
      <input_port name="do" type="std::string" />
      <input_port name="part" type="std::string" />
    </Action>
    <Action ID="robot_hold_heater_base">
      <input_port name="agent" type="std::string" />
      <input_port name="do" type="std::string" />
      <input_port name="part" type="std::string" />
    </Action>
    <Action ID="robot_hold_ring">
      <input_port name="agent" type="std::string" />
      <input_port name="do" type="std::string" />
      <input_port name="part" type="std::string" />
    </Action>
    <Action ID="robot_insert_heater_onto_base">
      <input_port name="agent" type="std::string" />
      <input_port name="do" type="std::string" />
      <input_port name="onto" type="std::string" />
      <input_port name="part" type="std::string" />
    </Action>
    <Action ID="robot_move_to_at_handover">
      <input_port name="agent" type="std::string" />
      <input_port name="at" type="std::string" />
      <input_port name="do" type="std::string" />
    </Action>
    <Action ID="robot_move_to_at_home">
      <input_port name="agent" type="std::string" />
      <input_port name="at" type="std::string" />
      <input_port name="do" type="std::string" />
    </Action>
    <Action ID="robot_pick_heater">
      <input_port name="agent" type="std::string" />
      <input_port name="do" type="std::string" />
      <input_port name="part" type="std::string" />
    </Action>
    <Action ID="robot_pick_ring">
      <input_port name="agent" type="std::string" />
      <input_port name="do" type="std::string" />
      <input_port name="part" type="std::string" />
    </Action>
    <Action ID="robot_place_heater_base_ring_at_fixture">
      <input_port name="agent" type="std::string" />
      <input_port name="at" type="std::string" />
      <input_port name="do" type="std::string" />
      <input_port name="part" type="std::string" />
    </Action>
    <Action ID="robot_release">
      <input_port name="agent" type="std::string" />
      <input_port name="do" type="std::string" />
    </Action>
  </TreeNodesModel>
</root>
