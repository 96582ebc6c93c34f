/* Empty: cffi knows size_t (python/CMakeLists.txt preprocesses the public headers). */
