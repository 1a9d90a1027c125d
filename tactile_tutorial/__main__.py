from tactile_tutorial.lab.cli import main

main()
