# The manual: every relative link in README.md and docs/**/*.md resolves (the file, and
# the #anchor to a heading of a Markdown file), and the front page stays short.
add_test(NAME docs.links COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/links_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(docs.links PROPERTIES LABELS unit TIMEOUT 60)
