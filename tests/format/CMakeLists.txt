# scripts/format.sh --check lists the tracked C++ files that differ from .clang-format and fails.
# The check over the whole tree (a CTest clang_format_check) is not registered yet: the tree has
# not been reformatted. What is tested already is the check itself: a deliberately unformatted
# file in a scratch checkout must fail it, named, and a formatted one pass.
add_test(NAME clang_format_check_fails_on_unformatted
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/format_check_fails_test.sh
          ${PROJECT_SOURCE_DIR}/scripts/format.sh ${PROJECT_SOURCE_DIR}/.clang-format)
set_tests_properties(clang_format_check_fails_on_unformatted PROPERTIES LABELS unit)
