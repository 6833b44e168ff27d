# Tests of the serial link (docs/protocol.md, docs/link.md): the codec alone, the link in one
# process over pseudo-terminals, and panservo link / emulate as real processes.
panservo_test(test_serial_codec codec_test.cpp LIBS panservo_serial_codec)
panservo_test(test_serial_link link_test.cpp LIBS panservo_app panservo_plugin_serial panservo_plugin_replay util)
# The replay back-end's registrar, kept whole, so that Sessions can name "replay:FILE".
target_link_libraries(test_serial_link PRIVATE
                      "$<LINK_LIBRARY:WHOLE_ARCHIVE,panservo_plugin_replay_registrar>")
panservo_test(test_serial_process process_test.cpp LIBS panservo_app panservo_plugin_serial util)
add_dependencies(test_serial_process panservo)
panservo_test(test_serial_host_link host_link_test.cpp LIBS panservo_plugin_serial)
panservo_test(test_serial_meters link_meters_test.cpp LIBS panservo_plugin_serial)
panservo_test(test_serial_transport transport_test.cpp LIBS panservo_serial_transport)

# A short libFuzzer run of the frame parser (cmake -DPANSERVO_SERIAL_FUZZ=ON; docs/testing.md):
# serial_fuzz_seeds writes one valid frame of every type into a fresh seed folder, then the
# fuzzer runs 5 s from it, growing its corpus in a folder of the build. A crash, a sanitizer
# report, a timeout of one input or a leak makes the fuzzer exit non-zero, which fails the test,
# and leaves the input that did it in tests/serial/fuzz/.
if(TARGET panservo_fuzz_parser)
  add_executable(serial_fuzz_seeds fuzz_seeds.cpp)
  target_link_libraries(serial_fuzz_seeds PRIVATE panservo_serial_codec)
  set(fuzz_out ${CMAKE_CURRENT_BINARY_DIR}/fuzz)
  add_test(NAME serial_fuzz_seeds COMMAND serial_fuzz_seeds ${fuzz_out}/seeds ${fuzz_out}/corpus)
  set_tests_properties(serial_fuzz_seeds PROPERTIES FIXTURES_SETUP serial_fuzz_corpus)
  add_test(NAME serial_fuzz_parser
           COMMAND panservo_fuzz_parser -max_total_time=5 -max_len=512 -seed=1 -timeout=5
                   -print_final_stats=1 -artifact_prefix=${fuzz_out}/ ${fuzz_out}/corpus
                   ${fuzz_out}/seeds)
  set_tests_properties(serial_fuzz_parser PROPERTIES FIXTURES_REQUIRED serial_fuzz_corpus
                                                     TIMEOUT 120)
endif()
