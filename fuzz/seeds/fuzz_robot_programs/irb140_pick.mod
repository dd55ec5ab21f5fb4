MODULE PickPlace
  ! A pick-and-place module for an IRB 140 in ABB RAPID, as RobotStudio writes one: targets as
  ! CONST robtargets (mm, quaternion, confdata, external axes), a jointtarget for home, a gripper
  ! tooldata and a work object; one inline target and one computed with Offs.
  ! pa10cal filter rewrites the targets' position and orientation and nothing else
  ! (docs/program-filter.md).
  PERS tooldata tGripper:=[TRUE,[[0,0,120],[1,0,0,0]],[1.2,[0,0,60],[1,0,0,0],0,0,0]];
  TASK PERS wobjdata wTable:=[FALSE,TRUE,"",[[500,0,300],[1,0,0,0]],[[0,0,0],[1,0,0,0]]];
  CONST jointtarget jHome:=[[0,20,-10,0,60,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  CONST robtarget pApproach:=[[615.48,121.94,370.15],[0.130402,-0.152164,0.978951,0.038691],[0,0,-1,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  CONST robtarget pPick:=[[130.63,0.00,150.46],[0.173648,0,0.984808,0],[0,0,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  VAR robtarget pPlace:=[[609.38,-122.29,532.70],[0.216234,0.160073,0.962188,-0.042585],[-1,-1,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];

  PROC main()
    MoveAbsJ jHome\NoEOffs, v1000, fine, tGripper;
    MoveJ pApproach, v1000, z50, tGripper;
    MoveL pPick, v200, fine, tGripper\WObj:=wTable;   ! down to the part
    WaitTime 0.5;
    MoveL Offs(pApproach,0,0,50), v200, z10, tGripper;   ! computed: left as it is
    MoveL [[608.89,53.27,291.58],[0.085090,0.130030,0.987672,0.018864],[0,0,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]], v500, z10, tGripper;
    MoveL pPlace, v500, fine, tGripper;
    MoveAbsJ jHome, v1000, fine, tGripper;
  ENDPROC
ENDMODULE
