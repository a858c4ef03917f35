cmake_minimum_required(VERSION 3.16)
project(apprentice_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(action_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/ArmCommand.msg"
  "msg/EyeImage.msg"
  "msg/TrainingExample.msg"
  "msg/TinmanState.msg"
  "msg/ImitationDone.msg"
  "msg/LearningProgress.msg"
  "srv/SetBehaviour.srv"
  "srv/AddExample.srv"
  "srv/ClearExamples.srv"
  "srv/TrainModel.srv"
  "srv/Evaluate.srv"
  "srv/SaveMemory.srv"
  "srv/LoadMemory.srv"
  "srv/MoveHome.srv"
  "action/Train.action"
  "action/Behave.action"
  DEPENDENCIES std_msgs builtin_interfaces action_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
