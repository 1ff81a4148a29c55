<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="Heater_assembly">
  <BehaviorTree ID="Heater_assembly">
    <ReactiveFallback name="Heater assembly">
      <Sequence name="taught path">
        <ReactiveSequence name="place base">
          <IsTrue name="gripper empty?" expected="true" question="gripper empty?" />
          <RetryUntilSuccessful name="retry pick" num_attempts="3">
            <Pick name="pick base" grasp="top;side" part="base" speed="0.25" />
          </RetryUntilSuccessful>
          <Place name="place base" part="base" target="fixture" />
        </ReactiveSequence>
        <Parallel name="hold and screw" success_count="-1" failure_count="1">
          <Hold name="hold lid" part="lid" />
          <Inverter name="not jammed">
            <IsTrue name="jammed?" expected="true" question="screw jammed?" />
          </Inverter>
        </Parallel>
      </Sequence>
      <ForceSuccess name="teach if unknown">
        <Teach name="teach" />
      </ForceSuccess>
    </ReactiveFallback>
  </BehaviorTree>
  <TreeNodesModel>
    <Action ID="Hold">
      <input_port name="part" type="std::string" />
    </Action>
    <Condition ID="IsTrue">
      <input_port name="expected" type="std::string" />
      <input_port name="question" type="std::string" />
    </Condition>
    <Action ID="Pick">
      <input_port name="grasp" type="std::string" />
      <input_port name="part" type="std::string" />
      <input_port name="speed" type="std::string" />
    </Action>
    <Action ID="Place">
      <input_port name="part" type="std::string" />
      <input_port name="target" type="std::string" />
    </Action>
    <Action ID="Teach" />
  </TreeNodesModel>
</root>
