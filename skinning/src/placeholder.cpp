namespace spherig {}
