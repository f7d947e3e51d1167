find_package(Boost 1.71 REQUIRED COMPONENTS program_options)

# The tools' own library: options, running, system tuning (tools/cli/).
add_library(turbo_cli STATIC cli/cli.cpp cli/system.cpp)
target_include_directories(turbo_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_link_libraries(turbo_cli PUBLIC turbo::turbo Boost::program_options PRIVATE turbo_warnings)

function(turbo_tool name)
    add_executable(${name} ${name}.cpp)
    target_link_libraries(${name} PRIVATE turbo_cli turbo_warnings)
    install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

turbo_tool(turbo-blade)
turbo_tool(turbo-source)
turbo_tool(turbo-plot)
turbo_tool(turbo-quality)
turbo_tool(turbo-convert)
turbo_tool(turbo-map)
turbo_tool(turbo-smooth)
turbo_tool(turbo-swap)
turbo_tool(turbo-advance)
# The driver: target turbo-driver (the library is "turbo"), program "turbo".
add_executable(turbo-driver turbo.cpp)
set_target_properties(turbo-driver PROPERTIES OUTPUT_NAME turbo)
target_link_libraries(turbo-driver PRIVATE turbo_cli turbo_warnings)
install(TARGETS turbo-driver RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
turbo_tool(turbo-refine)
turbo_tool(turbo-extrude)
# turbo-tet links TetGen (AGPL v3) through turbo::tet; no other tool does.
turbo_tool(turbo-tet)
target_link_libraries(turbo-tet PRIVATE turbo::tet)
