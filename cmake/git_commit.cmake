# Run at every build (not only at configure time), so that a binary, and every manifest and
# report it writes, names the commit it was built from. A tree with uncommitted changes to
# tracked files is marked "-dirty": such a build cannot be reproduced from the commit alone.
# Inputs: SOURCE_DIR, OUTPUT (the generated .cc). The file is rewritten only when the text
# changes, so an unchanged commit rebuilds nothing.
execute_process(COMMAND git rev-parse --short=12 HEAD
                WORKING_DIRECTORY ${SOURCE_DIR}
                OUTPUT_VARIABLE commit OUTPUT_STRIP_TRAILING_WHITESPACE
                RESULT_VARIABLE rev_parse_result ERROR_QUIET)
if(NOT rev_parse_result EQUAL 0 OR NOT commit)
  set(commit "unknown")
else()
  execute_process(COMMAND git diff-index --quiet HEAD --
                  WORKING_DIRECTORY ${SOURCE_DIR}
                  RESULT_VARIABLE dirty ERROR_QUIET)
  if(NOT dirty EQUAL 0)
    string(APPEND commit "-dirty")
  endif()
endif()
set(text "// Generated at build time by cmake/git_commit.cmake.\n#include \"phri/version.h\"\n\nnamespace phri {\nconst char* const kGitCommit = \"${commit}\";\n}  // namespace phri\n")
if(EXISTS ${OUTPUT})
  file(READ ${OUTPUT} previous)
else()
  set(previous "")
endif()
if(NOT previous STREQUAL text)
  file(WRITE ${OUTPUT} "${text}")
endif()
