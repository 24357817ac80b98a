add_subdirectory(knitsim)
