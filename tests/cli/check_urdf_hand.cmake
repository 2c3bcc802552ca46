# trigrasp-plan with a hand and an arm given at run time from their URDFs, and the table fitted
# to a scene cloud: the README's Robotiq example, the Robotiq on the iCub's arm (URDF), and
# --fit-table on table_mug.pcd. The JSON is read with CMake's own parser.
set(urdf ${DATA}/urdf)
set(view ${DATA}/views/tomato_v0.pcd)
foreach(f ${urdf}/robotiq-3f-gripper_articulated.urdf ${urdf}/iCubGazeboV2_5_visuomanip.model.urdf ${view} ${DATA}/clouds/table_mug.pcd)
  if(NOT EXISTS ${f})
    message(FATAL_ERROR "the shared data is missing (${f}): pass -DTRIGRASP_DATA_DIR=<shared/data>")
  endif()
endforeach()
set(robotiq --hand-urdf ${urdf}/robotiq-3f-gripper_articulated.urdf palm finger_1_link_3,finger_2_link_3,finger_middle_link_3
    --joint-limit finger_*_joint_1 0 1.2217 --joint-limit finger_*_joint_2 0 1.5708 --joint-limit finger_*_joint_3 -0.6632 1.0471
    --joint-limit palm_finger_1_joint -0.16 0.25 --joint-limit palm_finger_2_joint -0.25 0.16)

macro(run_plan expected_rc json_file)
  execute_process(COMMAND ${PLANNER} ${ARGN} --json ${json_file} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT "${rc}" MATCHES "^(${expected_rc})$")
    message(FATAL_ERROR "trigrasp-plan ${ARGN}: exit ${rc}, expected ${expected_rc}\n${out}\n${err}")
  endif()
  file(READ ${json_file} json)
endmacro()

# The README's example: a free-floating Robotiq, the views' table. A budget that never cuts the
# plan: what is checked is the URDF hand's output, and under the sanitizers the 1 s default ran
# out before the plan reached a grasp.
run_plan(0 ${WORK}/robotiq.json ${view} --table 0 0 1 0.10 ${robotiq} --budget 30)
string(JSON hand GET "${json}" grasps 0 hand)
string(JSON names LENGTH "${json}" grasps 0 hand_joint_names)
string(JSON joints LENGTH "${json}" grasps 0 hand_joints)
string(JSON arm_names LENGTH "${json}" grasps 0 arm_joint_names)
string(JSON above GET "${json}" grasps 0 above_table)
if(NOT hand STREQUAL "robotiq-3f-gripper_articulated" OR NOT names EQUAL 11 OR NOT joints EQUAL 11 OR NOT arm_names EQUAL 0 OR NOT above)
  message(FATAL_ERROR "Robotiq: hand '${hand}', ${names} joint names, ${joints} joints, ${arm_names} arm joint names, above the table ${above}")
endif()
# The limits given are the ones used: every joint within them.
foreach(k RANGE 10)
  string(JSON name GET "${json}" grasps 0 hand_joint_names ${k})
  string(JSON q GET "${json}" grasps 0 hand_joints ${k})
  if(name MATCHES "^finger_.*_joint_1$")
    set(lo 0)
    set(hi 1.2217)
  elseif(name MATCHES "^finger_.*_joint_2$")
    set(lo 0)
    set(hi 1.5708)
  elseif(name MATCHES "^finger_.*_joint_3$")
    set(lo -0.6632)
    set(hi 1.0471)
  else()
    set(lo -0.25)
    set(hi 0.25)
  endif()
  # CMake compares numbers as doubles with LESS and GREATER.
  if(q LESS ${lo} OR q GREATER ${hi})
    message(FATAL_ERROR "Robotiq: ${name} = ${q} outside [${lo}, ${hi}]")
  endif()
endforeach()

# The same hand on the iCub's right arm from its URDF (root_link to the hand frame): ten arm joints by name.
run_plan("0|3" ${WORK}/robotiq_arm.json ${view} --table 0 0 1 0.10 ${robotiq}
         --arm-urdf ${urdf}/iCubGazeboV2_5_visuomanip.model.urdf root_link r_hand_dh_frame --budget 3)
string(JSON n LENGTH "${json}" grasps)
if(n EQUAL 0)
  message(FATAL_ERROR "Robotiq on the iCub arm: no grasp solved at all")
endif()
string(JSON arm_names LENGTH "${json}" grasps 0 arm_joint_names)
string(JSON first GET "${json}" grasps 0 arm_joint_names 0)
string(JSON last GET "${json}" grasps 0 arm_joint_names 9)
if(NOT arm_names EQUAL 10 OR NOT first STREQUAL "torso_pitch" OR NOT last STREQUAL "r_wrist_yaw")
  message(FATAL_ERROR "Robotiq on the iCub arm: ${arm_names} arm joint names, '${first}' .. '${last}'")
endif()

# The table fitted to a scene cloud (camera frame, viewpoint at the origin), its normal toward the camera.
run_plan("0|3" ${WORK}/table_mug.json ${DATA}/clouds/table_mug.pcd --fit-table --hand barrett)
string(JSON a GET "${json}" support_plane 0)
string(JSON b GET "${json}" support_plane 1)
string(JSON c GET "${json}" support_plane 2)
string(JSON d GET "${json}" support_plane 3)
# Independent of the fit: the table's points, read as a + b y + c z + d = 0, lie about 0.8 m in
# front of the camera, facing it (d > 0: the origin is above the plane).
if(NOT d GREATER 0.4 OR NOT d LESS 0.7 OR NOT b LESS -0.7 OR NOT c LESS -0.4)
  message(FATAL_ERROR "--fit-table on table_mug.pcd: plane ${a} ${b} ${c} ${d}")
endif()

# Usage errors: URDF options without --hand-urdf, a bad tip list.
foreach(bad "--joint-limit;j;0;1" "--arm-urdf;f;a;b" "--hand-urdf;f;palm;a,b" "--table;0;0;1;0.1;--fit-table")
  execute_process(COMMAND ${PLANNER} ${bad} RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
  if(NOT rc EQUAL 2)
    message(FATAL_ERROR "trigrasp-plan ${bad}: exit ${rc}, expected 2 (usage)\n${err}")
  endif()
endforeach()
message(STATUS "trigrasp-plan: URDF hand and arm from the command line, table fitted")
