add_subdirectory(sim)
add_subdirectory(hokuyo)
add_subdirectory(create)
add_subdirectory(camera)
