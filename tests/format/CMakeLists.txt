# scripts/format.sh --check lists the tracked C++ files that differ from .clang-format and fails.
# clang_format_check runs it over the whole tree, so an unformatted file fails the test suite
# (and CI) by name; outside a git checkout it is skipped (exit 77: no list of tracked files).
# clang_format_check_fails_on_unformatted checks the check itself: a deliberately unformatted
# file in a scratch checkout must fail it, named, and a formatted one pass.
add_test(NAME clang_format_check
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/format.sh --check --root ${PROJECT_SOURCE_DIR})
set_tests_properties(clang_format_check PROPERTIES LABELS unit SKIP_RETURN_CODE 77)
add_test(NAME clang_format_check_fails_on_unformatted
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/format_check_fails_test.sh
          ${PROJECT_SOURCE_DIR}/scripts/format.sh ${PROJECT_SOURCE_DIR}/.clang-format)
set_tests_properties(clang_format_check_fails_on_unformatted PROPERTIES LABELS unit)
