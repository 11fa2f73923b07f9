# Generators of committed files. `cmake --build build --target config-doc` rewrites
# docs/config.md from the config key table; the test Config.ReferenceDocIsCurrent fails when the
# two differ.
add_executable(config_doc EXCLUDE_FROM_ALL config_doc.cpp)
target_link_libraries(config_doc PRIVATE intrude_io)
add_custom_target(config-doc
                  COMMAND config_doc ${CMAKE_SOURCE_DIR}/docs/config.md
                  COMMENT "Writing docs/config.md from src/intrude/io/config_schema.cpp"
                  VERBATIM)
