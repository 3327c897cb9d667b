# The install: `cmake --install` of this tree into a temporary prefix, the installed binaries run
# (a one-shot job, the daemon and the client talking to it), the installed systemd unit naming
# them; and the portable-build switches (ADH_NATIVE=OFF, ADH_MARCH) reaching the compiler.
if(TARGET adhpackd AND TARGET adhpack)
  add_test(NAME deploy_install
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR} ${CMAKE_COMMAND})
  set_tests_properties(deploy_install PROPERTIES LABELS "deploy" TIMEOUT 240)
endif()
