# test_cli_options: the table-driven option parser of the command line
# (cli_parse in native/cli/args.c) on its own.
target_sources(test_cli_options PRIVATE ${PROJECT_SOURCE_DIR}/native/cli/args.c)
target_include_directories(test_cli_options PRIVATE ${PROJECT_SOURCE_DIR}/native/cli)
