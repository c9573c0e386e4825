add_library(shapegen_lib rest_shape.cpp schema.cpp membrane_set.cpp)
target_include_directories(shapegen_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shapegen_lib PUBLIC rbc_common NLopt::nlopt)

add_executable(shapegen main.cpp)
target_link_libraries(shapegen PRIVATE shapegen_lib)
