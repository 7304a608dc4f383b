# The book's pages, in reading order. tests/test_book.py opens every page listed here.
# Entries go through the symlinks book/notebooks -> ../notebooks and
# book/exercises -> ../exercises: a toc entry outside book/ is silently dropped.
# Titles: chapters "NN · Title" (their notebooks' own headings), exercises
# "Exercise N · Title" (the same style; the exercises' own headings still read
# "Exercise N: title"). Only the student versions of the exercises are listed;
# exercises/source/ (with the solutions) and exercises/_build/ are excluded in
# _config.yml as well.
format: jb-book
root: intro
parts:
  - caption: The course
    chapters:
      - file: notebooks/00_idea
      - file: notebooks/01_world
      - file: notebooks/02_camera
      - file: notebooks/03_selection
      - file: notebooks/04_chimerge
      - file: notebooks/05_qlearning
      - file: notebooks/06_beyond
  - caption: Exercises
    chapters:
      - file: exercises/01_blob_features
        title: "Exercise 1 · Blob features with OpenCV"
      - file: exercises/02_discounted_stimulus
        title: "Exercise 2 · The discounted tactile stimulus"
      - file: exercises/03_stimulus_class
        title: "Exercise 3 · The ten classes of the stimulus"
      - file: exercises/04_pearson_r
        title: "Exercise 4 · Pearson's r and feature selection"
      - file: exercises/05_variation
        title: "Exercise 5 · The variation criterion: why f2 is rejected"
      - file: exercises/06_selection_rule
        title: "Exercise 6 · The selection rule, end to end"
      - file: exercises/07_pair_chi2
        title: "Exercise 7 · Chi2 of two adjacent intervals"
      - file: exercises/08_chimerge
        title: "Exercise 8 · ChiMerge"
      - file: exercises/09_interval_state
        title: "Exercise 9 · The state from intervals, with no ball in view"
      - file: exercises/10_q_update
        title: "Exercise 10 · The Q-learning update"
      - file: exercises/11_epsilon_greedy
        title: "Exercise 11 · Epsilon-greedy exploration"
  - caption: For instructors
    chapters:
      - file: instructors
  - caption: Reference
    chapters:
      - file: references
