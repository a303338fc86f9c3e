// Temporary: deleted once the folder has a real source file.
