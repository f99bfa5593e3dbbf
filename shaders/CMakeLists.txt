# Every .comp under passes/ and tests/ is compiled by glslang to SPIR-V at build time
# and embedded in the binary as a C array (glslangValidator --vn); a shader error
# fails the build. SPIR-V is never committed.
file(GLOB EMBER_PASS_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/passes/*.comp
  ${CMAKE_CURRENT_SOURCE_DIR}/tests/*.comp
  ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.comp)

set(EMBER_SPIRV_DIR ${CMAKE_CURRENT_BINARY_DIR}/spirv)
file(MAKE_DIRECTORY ${EMBER_SPIRV_DIR})

set(_headers "")
set(_table_entries "")
set(_includes "")
foreach(src ${EMBER_PASS_SOURCES})
  get_filename_component(stem ${src} NAME_WE)
  set(hdr ${EMBER_SPIRV_DIR}/${stem}.spv.h)
  add_custom_command(
    OUTPUT ${hdr}
    COMMAND Vulkan::glslangValidator --quiet --target-env vulkan1.3
            -I${CMAKE_CURRENT_SOURCE_DIR} --vn ember_spirv_${stem}
            --depfile ${hdr}.d -o ${hdr} ${src}
    DEPENDS ${src}
    DEPFILE ${hdr}.d
    COMMENT "glslang ${stem}.comp"
    VERBATIM)
  list(APPEND _headers ${hdr})
  string(APPEND _includes "#include \"${stem}.spv.h\"\n")
  string(APPEND _table_entries "    {\"${stem}\", ember_spirv_${stem}, sizeof(ember_spirv_${stem})},\n")
endforeach()

set(EMBER_SHADER_INCLUDES "${_includes}")
set(EMBER_SHADER_TABLE "${_table_entries}")
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/shader_table.cpp.in ${EMBER_SPIRV_DIR}/shader_table.cpp @ONLY)

add_library(ember_shaders STATIC ${EMBER_SPIRV_DIR}/shader_table.cpp ${_headers})
target_include_directories(ember_shaders PRIVATE ${EMBER_SPIRV_DIR} ${CMAKE_SOURCE_DIR}/src)

# The host/device contract (shaders/shared) is included by C++ as well.
add_library(ember_shared_headers INTERFACE)
target_include_directories(ember_shared_headers INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ember_shared_headers INTERFACE glm::glm)
