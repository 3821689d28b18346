"""What runs inside the sandbox's child processes, loaded there by file path: nothing here
imports the grader's own packages (the grader's side imports the codec, the format both
sides speak)."""
