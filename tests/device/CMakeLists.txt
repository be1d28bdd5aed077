# The device link: the codec alone, the serial port on real pseudo-terminals, and the whole link
# end to end with `dorsa master-sim` and `dorsa run --device` as two real processes.
dorsa_add_test(device_codec_test
  SOURCES codec_test.cpp
  LIBS dorsa_device_codec rapidcheck rapidcheck_gtest
  PROPERTIES LABELS "device")
dorsa_add_test(device_port_test
  SOURCES serial_port_test.cpp
  LIBS dorsa_device
  PROPERTIES LABELS "device")
dorsa_add_test(device_link_test
  SOURCES link_test.cpp
  LIBS nlohmann_json::nlohmann_json
  PROPERTIES LABELS "device;end-to-end" TIMEOUT 120)
target_compile_definitions(device_link_test PRIVATE DORSA_EXECUTABLE="$<TARGET_FILE:dorsa>")
add_dependencies(device_link_test dorsa)
