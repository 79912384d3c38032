# A program that links Relief as a library from the installed package (Relief::relief).
cmake_minimum_required(VERSION 3.25)
project(relief_embed_test LANGUAGES CXX)
find_package(Relief 0.1 CONFIG REQUIRED)
add_executable(relief_embed main.cpp)
target_link_libraries(relief_embed PRIVATE Relief::relief)
