# The holo verbs against a real launch of launch/demo.yaml (node info, topic info/bw/echo, param
# get/set, bag record -a/--duration), their usage errors, and bash completion.
if(NOT TARGET holo::testing OR NOT TARGET holo-node)
  message(STATUS "tests/cli not built: needs shared/testing and shared/cli")
  return()
endif()
holo_add_gtest(cli_verbs SOURCES verbs_test.cpp DEPS holo::launch holo::testing LABEL integration TIMEOUT 120)
foreach(dep holo holo-launch holo-node holo-topic holo-param holo-bag holo_bag_recorder holo_demo_publisher
            holo_demo_relay holo_demo_subscriber)
  if(TARGET ${dep})
    add_dependencies(test_cli_verbs ${dep})
  endif()
endforeach()
holo_add_gtest(cli_message_fields SOURCES message_fields_test.cpp DEPS holo::cli holo::msgs LABEL unit TIMEOUT 30)
add_test(NAME cli.completion
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/completion_test.sh ${CMAKE_BINARY_DIR}/bin/holo
                 ${CMAKE_BINARY_DIR}/share/bash-completion/completions/holo)
set_tests_properties(cli.completion PROPERTIES LABELS unit TIMEOUT 60)
