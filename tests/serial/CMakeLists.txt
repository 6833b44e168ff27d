# Tests of the serial link (docs/protocol.md, docs/link.md): the codec alone, the link in one
# process over pseudo-terminals, and panservo link / emulate as real processes.
panservo_test(serial_codec_test codec_test.cpp LIBS panservo_serial_codec)
panservo_test(serial_link_test link_test.cpp LIBS panservo_plugin_serial util)
panservo_test(serial_process_test process_test.cpp LIBS panservo_plugin_serial util)
add_dependencies(serial_process_test panservo)

# A short libFuzzer run of the frame parser (cmake -DPANSERVO_SERIAL_FUZZ=ON with clang).
if(TARGET panservo_fuzz_parser)
  add_test(NAME serial_fuzz_parser
           COMMAND panservo_fuzz_parser -max_total_time=10 -max_len=512 -seed=1)
endif()
