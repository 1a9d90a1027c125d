from tactile_tutorial.cli import main

main()
