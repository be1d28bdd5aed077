# dorsa_device_codec: the wire format alone (no engine), what the firmware would hold and the
# fuzzer exercises; dorsa_device: the serial line, the host's link and the emulated master.
add_library(dorsa_device_codec STATIC
  codec/cobs.cpp
  codec/frame_codec.cpp
  codec/messages.cpp
)
target_include_directories(dorsa_device_codec PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dorsa_device_codec PUBLIC dorsa_plan PRIVATE dorsa_warnings)

if(NOT DORSA_FUZZ)
  find_package(Threads REQUIRED)
  add_library(dorsa_device STATIC
    serial/receive_thread.cpp
    serial/serial_port.cpp
    serial/pseudo_terminal.cpp
    link/master_link.cpp
    link/device_run.cpp
    master/master_emulator.cpp
  )
  target_include_directories(dorsa_device PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(dorsa_device
    PUBLIC dorsa_device_codec dorsa_engine_loop Boost::headers
    PRIVATE fmt::fmt util Threads::Threads dorsa_warnings)
endif()
