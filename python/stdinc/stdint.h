/* Empty: cffi knows the fixed-width integer types. */
