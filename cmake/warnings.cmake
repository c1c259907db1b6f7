# Warning flags for every target of the project (warnings clean is a requirement).
add_compile_options(-Wall -Wextra -Wshadow)
