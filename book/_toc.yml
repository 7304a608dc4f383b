# The book's pages, in reading order. tests/test_book.py opens every page listed here.
# Entries go through the symlinks book/notebooks -> ../notebooks and
# book/exercises -> ../exercises: a toc entry outside book/ is silently dropped.
# Only the student versions of the exercises are listed; exercises/source/ (with the
# solutions) and exercises/_build/ are excluded in _config.yml as well.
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
      - file: exercises/01_discounted_stimulus
      - file: exercises/02_stimulus_class
      - file: exercises/03_pearson_r
      - file: exercises/04_pair_chi2
      - file: exercises/05_chimerge
      - file: exercises/06_q_update
      - file: exercises/07_epsilon_greedy
      - file: exercises/08_blob_features
  - caption: For instructors
    chapters:
      - file: instructors
  - caption: Reference
    chapters:
      - file: references
