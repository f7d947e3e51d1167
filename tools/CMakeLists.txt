find_package(Boost 1.71 REQUIRED COMPONENTS program_options)

function(turbo_tool name)
    add_executable(${name} ${name}.cpp)
    target_link_libraries(${name} PRIVATE turbo::turbo Boost::program_options turbo_warnings)
    install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

turbo_tool(turbo-blade)
