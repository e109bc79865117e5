# Consumer tests: a tiny project (consumer/) built against hjc the two ways a
# user does. package_install installs this build into a scratch prefix (the
# fixture), package_find_package builds the consumer with find_package(hjc)
# against it and runs it; package_add_subdirectory builds hjc from source
# inside the consumer (slow: it compiles the whole library again).
set(prefix ${CMAKE_CURRENT_BINARY_DIR}/prefix)

add_test(NAME package_install
  COMMAND ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix ${prefix} --config $<CONFIG>)
set_tests_properties(package_install PROPERTIES FIXTURES_SETUP hjc_installed LABELS package)

add_test(NAME package_find_package
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DBUILD=${CMAKE_CURRENT_BINARY_DIR}/consumer-find-package
    -DGENERATOR=${CMAKE_GENERATOR}
    -DPREFIX=${prefix}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
set_tests_properties(package_find_package PROPERTIES
  FIXTURES_REQUIRED hjc_installed LABELS package TIMEOUT 300)

add_test(NAME package_add_subdirectory
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DBUILD=${CMAKE_CURRENT_BINARY_DIR}/consumer-add-subdirectory
    -DGENERATOR=${CMAKE_GENERATOR}
    -DHJC_SOURCE=${PROJECT_SOURCE_DIR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
set_tests_properties(package_add_subdirectory PROPERTIES LABELS "package;slow" TIMEOUT 1200)
