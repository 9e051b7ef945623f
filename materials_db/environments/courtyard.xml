<?xml version="1.0" encoding="UTF-8"?>
<environment id="courtyard" name="Courtyard" file="hdri/courtyard.exr" intensity="1" tags="day outdoor urban"/>
