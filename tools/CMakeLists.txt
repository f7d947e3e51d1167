find_package(Boost 1.71 REQUIRED COMPONENTS program_options)

function(turbo_tool name)
    add_executable(${name} ${name}.cpp)
    target_link_libraries(${name} PRIVATE turbo::turbo Boost::program_options turbo_warnings)
    install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

turbo_tool(turbo-blade)
turbo_tool(turbo-source)
turbo_tool(turbo-plot)
turbo_tool(turbo-quality)
turbo_tool(turbo-convert)
turbo_tool(turbo-map)
