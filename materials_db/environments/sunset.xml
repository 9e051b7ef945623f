<?xml version="1.0" encoding="UTF-8"?>
<environment id="sunset" name="Sunset" file="hdri/sunset.exr" intensity="1" tags="day outdoor sunset"/>
