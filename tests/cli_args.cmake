# test_cli_args: the command line's shared parser, native/cli/args.c, on its own.
target_sources(test_cli_args PRIVATE ${PROJECT_SOURCE_DIR}/native/cli/args.c)
target_include_directories(test_cli_args PRIVATE ${PROJECT_SOURCE_DIR}/native/cli)
