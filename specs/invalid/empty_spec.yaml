# expect: spec is empty
# a file with nothing but comments
